//! Massless tracer particles: pre-filled in the cavity, advected with the
//! fluid, removed at the outlet; the low-velocity fraction and the speed
//! histogram of the seed's thrombogenicity assessment.
//!
//! Advection is Heun's second-order Runge-Kutta scheme between two fluid
//! states $\mathbf u^n$, $\mathbf u^{n+1}$:
//! $$\mathbf k_1 = \mathbf u^n(\mathbf x^n),\quad
//!   \mathbf k_2 = \mathbf u^{n+1}(\mathbf x^n + \Delta t\,\mathbf k_1),\quad
//!   \mathbf x^{n+1} = \mathbf x^n + \tfrac{\Delta t}{2}(\mathbf k_1 + \mathbf k_2).$$
//! (With $\mathbf u^{n+1} = \mathbf u^n$ it is still second order in a
//! steady field.) Velocities are sampled by trilinear interpolation of the
//! grid velocity ([`GridVelocity`]).
//!
//! The low-velocity fraction (seed 001, sec. 3.7) is the number of
//! particles *still in the cavity* with $|\mathbf u| < u_{thr}$ divided by
//! the number of *pre-filled* particles, so particles that were ejected
//! count in the denominator only.

use crate::error::{CouplingError, positive};
use crate::grid::Grid;
use rayon::prelude::*;

/// Particles per parallel task: a task's work (a few trilinear samples per
/// particle) well above the cost of handing it to a thread.
const PARTICLES_PER_TASK: usize = 2048;

/// Something that gives a velocity [m/s] at a point [m], `None` where it
/// is not defined (outside the grid).
pub trait VelocitySampler {
    fn velocity_m_s(&self, x_m: [f64; 3]) -> Option<[f64; 3]>;
}

/// Trilinear interpolation of a 3-block grid velocity field [m/s].
#[derive(Debug, Clone, Copy)]
pub struct GridVelocity<'a> {
    pub grid: &'a Grid,
    pub velocity_m_s: &'a [f64],
}

impl VelocitySampler for GridVelocity<'_> {
    #[inline]
    fn velocity_m_s(&self, x_m: [f64; 3]) -> Option<[f64; 3]> {
        let mut u = [0.0; 3];
        self.grid
            .trilinear(self.velocity_m_s, 3, x_m, &mut u)
            .then_some(u)
    }
}

/// Fate of a particle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ParticleState {
    /// In the cavity.
    Active,
    /// Left through the outlet.
    Ejected,
    /// Left the region where the velocity is defined (a fault to count).
    Lost,
}

/// A set of tracers.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct Tracers {
    pub position_m: Vec<[f64; 3]>,
    pub state: Vec<ParticleState>,
    /// Spacing of the pre-fill lattice [m].
    pub spacing_m: f64,
}

/// Counts of a set of tracers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TracerCounts {
    pub prefilled: usize,
    pub active: usize,
    pub ejected: usize,
    pub lost: usize,
}

impl Tracers {
    /// Pre-fill the region `inside` within the box [`lo`, `hi`] with about
    /// `target` particles on a uniform cubic lattice (cell-centred, so the
    /// spacing $s$ satisfies $N s^3 \approx V$). The spacing is chosen in two
    /// passes: the box volume gives a first estimate of the inside volume,
    /// the count at that spacing corrects it.
    pub fn prefill(
        lo_m: [f64; 3],
        hi_m: [f64; 3],
        target: usize,
        inside: impl Fn([f64; 3]) -> bool,
    ) -> Result<Self, CouplingError> {
        if !(1..=100_000_000).contains(&target) {
            return Err(CouplingError::OutOfRange {
                name: "particles.count",
                value: target as f64,
                allowed: "1..=1e8",
            });
        }
        let ext: Vec<f64> = (0..3).map(|a| hi_m[a] - lo_m[a]).collect();
        for (a, &e) in ext.iter().enumerate() {
            if !(e.is_finite() && e > 0.0) {
                return Err(CouplingError::OutOfRange {
                    name: ["particles.box.x", "particles.box.y", "particles.box.z"][a],
                    value: e,
                    allowed: "hi > lo, finite",
                });
            }
        }
        let lattice = |s: f64, out: Option<&mut Vec<[f64; 3]>>| -> usize {
            let n = [0, 1, 2].map(|a| (ext[a] / s).floor().max(1.0) as usize);
            let mut count = 0;
            let mut out = out;
            for k in 0..n[2] {
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        let x = [
                            lo_m[0] + (i as f64 + 0.5) * s,
                            lo_m[1] + (j as f64 + 0.5) * s,
                            lo_m[2] + (k as f64 + 0.5) * s,
                        ];
                        if inside(x) {
                            count += 1;
                            if let Some(o) = out.as_deref_mut() {
                                o.push(x);
                            }
                        }
                    }
                }
            }
            count
        };
        let box_volume = ext[0] * ext[1] * ext[2];
        let s0 = (box_volume / target as f64).cbrt();
        let n0 = lattice(s0, None);
        if n0 == 0 {
            return Err(CouplingError::OutOfRange {
                name: "particles: points inside the cavity",
                value: 0.0,
                allowed: ">= 1 (the inside test is false on the whole box)",
            });
        }
        let spacing = (n0 as f64 * s0 * s0 * s0 / target as f64).cbrt();
        let mut position_m = Vec::with_capacity(target + target / 4);
        lattice(spacing, Some(&mut position_m));
        let state = vec![ParticleState::Active; position_m.len()];
        Ok(Tracers {
            position_m,
            state,
            spacing_m: spacing,
        })
    }

    pub fn counts(&self) -> TracerCounts {
        let mut c = TracerCounts {
            prefilled: self.position_m.len(),
            ..Default::default()
        };
        for s in &self.state {
            match s {
                ParticleState::Active => c.active += 1,
                ParticleState::Ejected => c.ejected += 1,
                ParticleState::Lost => c.lost += 1,
            }
        }
        c
    }

    /// One Heun step of `dt_s` [s] between the fluid states `now` and
    /// `next`; particles for which `has_left` holds afterwards are ejected.
    /// Allocates nothing. The particles move in parallel (each on its own:
    /// the same result for any number of threads).
    pub fn advect<S0: VelocitySampler + Sync, S1: VelocitySampler + Sync>(
        &mut self,
        dt_s: f64,
        now: &S0,
        next: &S1,
        has_left: impl Fn([f64; 3]) -> bool + Sync,
    ) -> Result<(), CouplingError> {
        positive("particles.dt_s", dt_s)?;
        self.position_m
            .par_iter_mut()
            .zip(self.state.par_iter_mut())
            .with_min_len(PARTICLES_PER_TASK)
            .for_each(|(x, st)| {
                if *st != ParticleState::Active {
                    return;
                }
                let Some(k1) = now.velocity_m_s(*x) else {
                    *st = ParticleState::Lost;
                    return;
                };
                let predictor = [0, 1, 2].map(|a| x[a] + dt_s * k1[a]);
                let Some(k2) = next.velocity_m_s(predictor) else {
                    *st = ParticleState::Lost;
                    return;
                };
                for a in 0..3 {
                    x[a] += 0.5 * dt_s * (k1[a] + k2[a]);
                }
                if has_left(*x) {
                    *st = ParticleState::Ejected;
                }
            });
        Ok(())
    }

    /// The seed's low-velocity fraction: active particles with
    /// $|\mathbf u| <$ `threshold_m_s`, over all pre-filled ones.
    pub fn low_velocity_fraction<S: VelocitySampler + Sync>(
        &self,
        velocity: &S,
        threshold_m_s: f64,
    ) -> f64 {
        let n = self.position_m.len();
        if n == 0 {
            return 0.0;
        }
        let t2 = threshold_m_s * threshold_m_s;
        let slow = self
            .position_m
            .par_iter()
            .zip(&self.state)
            .with_min_len(PARTICLES_PER_TASK)
            .filter(|(_, s)| **s == ParticleState::Active)
            .filter(|(x, _)| {
                velocity
                    .velocity_m_s(**x)
                    .is_some_and(|u| u[0] * u[0] + u[1] * u[1] + u[2] * u[2] < t2)
            })
            .count();
        slow as f64 / n as f64
    }

    /// Speed histogram of the active particles: bin $b$ counts speeds in
    /// $[b w, (b+1) w)$, the last bin everything above. Overwrites `bins`.
    pub fn speed_histogram<S: VelocitySampler>(
        &self,
        velocity: &S,
        bin_width_m_s: f64,
        bins: &mut [usize],
    ) {
        for b in bins.iter_mut() {
            *b = 0;
        }
        let nb = bins.len();
        if nb == 0 {
            return;
        }
        for (x, s) in self.position_m.iter().zip(&self.state) {
            if *s != ParticleState::Active {
                continue;
            }
            if let Some(u) = velocity.velocity_m_s(*x) {
                let speed = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
                let b = ((speed / bin_width_m_s) as usize).min(nb - 1);
                bins[b] += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Analytic<F: Fn([f64; 3]) -> [f64; 3]>(F);
    impl<F: Fn([f64; 3]) -> [f64; 3]> VelocitySampler for Analytic<F> {
        fn velocity_m_s(&self, x: [f64; 3]) -> Option<[f64; 3]> {
            Some((self.0)(x))
        }
    }

    #[test]
    fn prefill_hits_the_target_count_uniformly() {
        let r = 0.02;
        let t = Tracers::prefill([-r; 3], [r; 3], 100_000, |x| {
            x[0] * x[0] + x[1] * x[1] + x[2] * x[2] < r * r
        })
        .unwrap();
        let n = t.counts().prefilled;
        assert!((n as f64 / 1e5 - 1.0).abs() < 0.02, "{n}");
        // uniform: the inner sphere of half radius holds 1/8 of them
        let inner = t
            .position_m
            .iter()
            .filter(|x| x[0] * x[0] + x[1] * x[1] + x[2] * x[2] < 0.25 * r * r)
            .count();
        assert!((inner as f64 / n as f64 - 0.125).abs() < 0.005);
        assert!(Tracers::prefill([0.0; 3], [1.0; 3], 10, |_| false).is_err());
        assert!(Tracers::prefill([0.0; 3], [0.0; 3], 10, |_| true).is_err());
    }

    /// Solid-body rotation: one revolution returns the particle to its start,
    /// with a second-order error in dt.
    #[test]
    fn heun_is_second_order_on_a_rotation() {
        let omega = 2.0 * std::f64::consts::PI; // 1 rev/s
        let field = Analytic(move |x: [f64; 3]| [-omega * x[1], omega * x[0], 0.0]);
        let mut errors = Vec::new();
        for steps in [100usize, 200, 400] {
            let mut t = Tracers {
                position_m: vec![[0.01, 0.0, 0.0]],
                state: vec![ParticleState::Active],
                spacing_m: 0.0,
            };
            for _ in 0..steps {
                t.advect(1.0 / steps as f64, &field, &field, |_| false)
                    .unwrap();
            }
            let x = t.position_m[0];
            errors.push(((x[0] - 0.01).powi(2) + x[1].powi(2)).sqrt() / 0.01);
        }
        for k in 1..3 {
            let order = (errors[k - 1] / errors[k]).log2();
            assert!((order - 2.0).abs() < 0.15, "{errors:?}");
        }
        assert!(errors[2] < 1e-3);
    }

    #[test]
    fn outlet_removal_and_low_velocity_fraction_over_all_prefilled() {
        // speed grows with x: u = (0, 0, x / 0.01 m/s) in a unit-ish box
        let field = Analytic(|x: [f64; 3]| [0.0, 0.0, x[0] / 0.01]);
        let mut t = Tracers::prefill([0.0; 3], [0.01, 0.01, 0.01], 8000, |_| true).unwrap();
        let n = t.counts().prefilled;
        // speeds are uniform in [0, 1] m/s: 20 % below 0.2 m/s
        let f0 = t.low_velocity_fraction(&field, 0.2);
        assert!((f0 - 0.2).abs() < 0.03, "{f0}");
        // advect 20 ms: x does not change, so a particle leaves exactly when
        // z0 + u(x0) t > 0.01
        let start = t.position_m.clone();
        for _ in 0..20 {
            t.advect(1e-3, &field, &field, |x| x[2] > 0.01).unwrap();
        }
        let c = t.counts();
        assert_eq!(c.prefilled, n);
        let stays = |x: &[f64; 3]| x[2] + x[0] / 0.01 * 0.02 <= 0.01 - 1e-12;
        let expected_active = start.iter().filter(|x| stays(x)).count();
        assert_eq!(c.active, expected_active);
        assert_eq!(c.ejected, n - expected_active);
        // the fraction counts the slow particles still inside over all pre-filled
        let slow_inside = start
            .iter()
            .filter(|x| stays(x) && x[0] / 0.01 < 0.2)
            .count();
        let f1 = t.low_velocity_fraction(&field, 0.2);
        assert!((f1 - slow_inside as f64 / n as f64).abs() < 1e-12);
        assert!(f1 < f0);
        let mut bins = [0usize; 6];
        t.speed_histogram(&field, 0.2, &mut bins);
        assert_eq!(bins.iter().sum::<usize>(), c.active);
        assert!((bins[0] as f64 - f1 * n as f64).abs() < 0.5);
    }

    /// The parallel advection gives the same bits on one thread and on
    /// three (8,000 particles: several tasks of `PARTICLES_PER_TASK`), with
    /// some particles ejected on the way.
    #[test]
    fn advection_is_the_same_for_any_number_of_threads() {
        let field = Analytic(|x: [f64; 3]| [300.0 * x[1], -200.0 * x[0], x[0] / 0.01]);
        let run = |threads: usize| {
            crate::on_threads(threads, || {
                let mut t = Tracers::prefill([0.0; 3], [0.01, 0.01, 0.01], 8000, |_| true).unwrap();
                for _ in 0..20 {
                    t.advect(1e-3, &field, &field, |x| x[2] > 0.01).unwrap();
                }
                let lvf = t.low_velocity_fraction(&field, 0.2);
                (t, lvf)
            })
        };
        let ((a, fa), (b, fb)) = (run(1), run(3));
        let bits = |t: &Tracers| -> Vec<u64> {
            t.position_m.iter().flatten().map(|v| v.to_bits()).collect()
        };
        assert_eq!(bits(&a), bits(&b));
        assert_eq!(a.state, b.state);
        assert_eq!(fa.to_bits(), fb.to_bits());
        let c = a.counts();
        assert!(c.ejected > 0 && c.active > 0, "{c:?}");
    }

    #[test]
    fn grid_velocity_sampler_and_lost_particles() {
        let g = Grid::new([0.0; 3], 0.001, [5, 5, 5], [false; 3]).unwrap();
        let mut u = vec![0.0; 3 * g.nodes()];
        for v in u[..g.nodes()].iter_mut() {
            *v = 0.1;
        }
        let s = GridVelocity {
            grid: &g,
            velocity_m_s: &u,
        };
        let mut t = Tracers {
            position_m: vec![[0.002, 0.002, 0.002], [0.0039, 0.002, 0.002]],
            state: vec![ParticleState::Active; 2],
            spacing_m: 0.0,
        };
        t.advect(0.005, &s, &s, |_| false).unwrap();
        assert!((t.position_m[0][0] - 0.0025).abs() < 1e-12);
        assert_eq!(t.state[1], ParticleState::Lost);
    }
}
