//! Pulsatile (Womersley) flow in a plane channel driven by an oscillating
//! body force $F(t) = F_0\cos\omega t$ per unit mass.
//!
//! With half-width $h$, $\eta$ the distance from the centre plane and
//! $\lambda = \sqrt{i\omega/\nu}$, the periodic solution is
//! $u = \mathrm{Re}\big[\tfrac{F_0}{i\omega}\big(1 - \tfrac{\cosh\lambda\eta}{\cosh\lambda h}\big)e^{i\omega t}\big]$
//! and the wall shear stress
//! $\tau_w = \mathrm{Re}\big[\rho\nu\,\tfrac{F_0}{i\omega}\,\lambda\tanh(\lambda h)\,e^{i\omega t}\big]$.
//! The Womersley number is $\alpha = h\sqrt{\omega/\nu}$.
//!
//! The measured wall shear is the solver's viscous stress $\sigma_{xy}$ at the
//! three nodes nearest the wall (distances 1/2, 3/2, 5/2), extrapolated
//! quadratically to the wall, $\tau_w = (15\sigma_1 - 10\sigma_2 + 3\sigma_3)/8$; its amplitude and phase come from a Fourier projection over
//! one period. The run starts from the exact velocity at $t = 0$, warms up
//! for one period and measures during the next.

use crate::collision::Operator;
use crate::error::LbmError;
use crate::fluid::{Fluid, FluidConfig};
use std::f64::consts::PI;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Cx(f64, f64);

impl Cx {
    fn mul(self, o: Cx) -> Cx {
        Cx(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: Cx) -> Cx {
        let d = o.0 * o.0 + o.1 * o.1;
        Cx(
            (self.0 * o.0 + self.1 * o.1) / d,
            (self.1 * o.0 - self.0 * o.1) / d,
        )
    }
    fn cosh(self) -> Cx {
        Cx(self.0.cosh() * self.1.cos(), self.0.sinh() * self.1.sin())
    }
    fn sinh(self) -> Cx {
        Cx(self.0.sinh() * self.1.cos(), self.0.cosh() * self.1.sin())
    }
    fn abs(self) -> f64 {
        self.0.hypot(self.1)
    }
    fn arg(self) -> f64 {
        self.1.atan2(self.0)
    }
}

#[derive(Debug, Clone)]
pub struct Pulsatile {
    pub womersley_number: f64,
    /// max |u - u_exact| / max |u_exact| over the measured period.
    pub profile_error: f64,
    /// |tau_w measured| / |tau_w exact| - 1.
    pub wall_shear_amplitude_error: f64,
    /// arg(tau_w measured) - arg(tau_w exact) [rad].
    pub wall_shear_phase_error_rad: f64,
    /// Phase of the exact wall shear relative to the force [rad].
    pub wall_shear_phase_exact_rad: f64,
}

/// Channel of `gap` nodes at Womersley number `alpha`, viscosity `nu`,
/// peak speed near `u_peak` (all lattice units).
pub fn channel(
    gap: usize,
    alpha: f64,
    nu: f64,
    u_peak: f64,
    operator: Operator,
) -> Result<Pulsatile, LbmError> {
    let ny = gap + 2;
    let mut cfg = FluidConfig::lattice([1, ny, 1], nu, operator);
    cfg.periodic = [true, false, true];
    let mut f = Fluid::<f64>::new(&cfg)?;
    f.close_non_periodic_faces();
    let h = 0.5 * gap as f64;
    let yc = 0.5 + h;
    // an integer, even period in steps, so the Fourier projection is exact
    let period = ((2.0 * PI * h * h / (alpha * alpha * nu)).round() as u64).next_multiple_of(2);
    let omega = 2.0 * PI / period as f64;
    let f0 = u_peak * omega;
    let lambda = Cx((omega / (2.0 * nu)).sqrt(), (omega / (2.0 * nu)).sqrt());
    let amp = Cx(f0, 0.0).div(Cx(0.0, omega)); // F0 / (i omega)
    let lh = lambda.mul(Cx(h, 0.0));
    let profile = |y: f64| -> Cx {
        let r = lambda.mul(Cx(y - yc, 0.0)).cosh().div(lh.cosh());
        amp.mul(Cx(1.0 - r.0, -r.1))
    };
    // rho = 1 in lattice units
    let tau_exact = amp
        .mul(lambda)
        .mul(lh.sinh().div(lh.cosh()))
        .mul(Cx(nu, 0.0));
    let at = |c: Cx, t: f64| c.0 * (omega * t).cos() - c.1 * (omega * t).sin();
    f.initialise(|p| (1.0, [at(profile(p[1]), 0.0), 0.0, 0.0]));
    let force = |t: u64| [f0 * (omega * t as f64).cos(), 0.0, 0.0];
    let mut max_err: f64 = 0.0;
    let mut max_u: f64 = 0.0;
    let mut tau_m = Cx(0.0, 0.0);
    let (c1, c2, c3) = (
        f.cell_index([0, 1, 0]),
        f.cell_index([0, 2, 0]),
        f.cell_index([0, 3, 0]),
    );
    for _ in 0..period {
        f.set_uniform_force_density(force(f.time_step()));
        f.step()?;
    }
    for _ in 0..period {
        f.set_uniform_force_density(force(f.time_step()));
        f.step()?;
        let t = f.time_step();
        f.set_uniform_force_density(force(t));
        let tt = t as f64;
        for y in 1..ny - 1 {
            let u = f.density_velocity_lattice(f.cell_index([0, y, 0])).1[0];
            let ue = at(profile(y as f64), tt);
            max_err = max_err.max((u - ue).abs());
            max_u = max_u.max(ue.abs());
        }
        // lower wall: fluid above, tau_w = sigma_xy
        let s1 = f.viscous_stress_pa(c1)[3];
        let s2 = f.viscous_stress_pa(c2)[3];
        let s3 = f.viscous_stress_pa(c3)[3];
        let tw = (15.0 * s1 - 10.0 * s2 + 3.0 * s3) / 8.0;
        let ph = omega * tt;
        tau_m.0 += 2.0 / period as f64 * tw * ph.cos();
        tau_m.1 += 2.0 / period as f64 * tw * ph.sin();
    }
    // tau(t) = Re[T e^{i w t}] = T.re cos - T.im sin: the projection gives (T.re, -T.im)
    let tau_m = Cx(tau_m.0, -tau_m.1);
    let mut dphase = tau_m.arg() - tau_exact.arg();
    if dphase > PI {
        dphase -= 2.0 * PI;
    } else if dphase < -PI {
        dphase += 2.0 * PI;
    }
    Ok(Pulsatile {
        womersley_number: h * (omega / nu).sqrt(),
        profile_error: max_err / max_u,
        wall_shear_amplitude_error: tau_m.abs() / tau_exact.abs() - 1.0,
        wall_shear_phase_error_rad: dphase,
        wall_shear_phase_exact_rad: tau_exact.arg(),
    })
}
