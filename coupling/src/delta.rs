//! Discrete delta kernels of the immersed-boundary method.
//!
//! The 3D kernel is a tensor product of a 1D kernel $\phi$ in grid units:
//! $$\delta_h(\mathbf x) = \frac{1}{h^3}\prod_{a=1}^{3}\phi\!\left(\frac{x_a}{h}\right).$$
//! Both kernels satisfy, for every shift $s$, the partition of unity
//! $\sum_j \phi(s - j) = 1$ (the spread force equals the marker force) and
//! the first-moment condition $\sum_j (s - j)\,\phi(s - j) = 0$ (linear fields
//! interpolate exactly, torque is conserved).
//!
//! - Peskin 4-point (Peskin 2002, Acta Numerica 11, eq. 6.27), support
//!   $|r| < 2$, also $\sum_j \phi^2(s-j) = 3/8$:
//!   $\phi(r) = \frac18\left(3 - 2|r| + \sqrt{1 + 4|r| - 4r^2}\right)$ for $|r| \le 1$,
//!   $\phi(r) = \frac18\left(5 - 2|r| - \sqrt{-7 + 12|r| - 4r^2}\right)$ for $1 \le |r| \le 2$.
//! - Roma 3-point (Roma, Peskin and Berger 1999, J. Comput. Phys. 153),
//!   support $|r| < 3/2$, $\sum_j \phi^2(s-j) = 1/2$:
//!   $\phi(r) = \frac13\left(1 + \sqrt{1 - 3r^2}\right)$ for $|r| \le 1/2$,
//!   $\phi(r) = \frac16\left(5 - 3|r| - \sqrt{1 - 3(1 - |r|)^2}\right)$ for $1/2 \le |r| \le 3/2$.
//!
//! Peskin 4-point is the default: it also satisfies the even-odd condition,
//! which suppresses checkerboard modes, at the cost of a wider interface
//! (64 nodes per marker instead of 27).

/// A 1D discrete delta kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernel {
    /// Peskin 4-point, support 4 nodes per axis (the default).
    #[default]
    Peskin4,
    /// Roma 3-point, support 3 nodes per axis.
    Roma3,
}

/// Most nodes per axis in a kernel's support.
pub const MAX_SUPPORT: usize = 4;

impl Kernel {
    /// Half-width of the support in grid units.
    pub fn half_width(self) -> f64 {
        match self {
            Kernel::Peskin4 => 2.0,
            Kernel::Roma3 => 1.5,
        }
    }

    /// How far the diffuse wall of this kernel acts inside the fluid, in
    /// grid units: the marker retraction $r_d$ that puts the effective
    /// wall on the surface ([`crate::ib::MarkerSet`]). Measured in the
    /// `ib-poiseuille` problem (five multi-direct iterations, pipe axis off
    /// the grid) from the flow rate, $Q/Q_0 = (1 - r_d h/R)^4$ without
    /// retraction: Peskin 4-point $Q/Q_0$ = 0.7892 at $R = 8h$ and 0.8897
    /// at $16h$ ($r_d$ = 0.460 and 0.461), Roma 3-point 0.8322 and 0.9139
    /// (0.359 and 0.356). With these retractions $Q/Q_0$ is 0.9979, 0.9988
    /// (Peskin) and 1.0003, 1.0007 (Roma) (`SYSTOLE_STEADY=1
    /// SYSTOLE_RETRACTION=... cargo run --release -p coupling --example
    /// ib_womersley_resolution -- 8 16`, 2026-12-23).
    pub fn effective_wall_offset_cells(self) -> f64 {
        match self {
            Kernel::Peskin4 => 0.46,
            Kernel::Roma3 => 0.36,
        }
    }

    /// Nodes per axis in the support.
    pub fn support(self) -> usize {
        match self {
            Kernel::Peskin4 => 4,
            Kernel::Roma3 => 3,
        }
    }

    /// $\phi(r)$, $r$ in grid units.
    #[inline]
    pub fn phi(self, r: f64) -> f64 {
        let a = r.abs();
        match self {
            Kernel::Peskin4 => {
                if a <= 1.0 {
                    0.125 * (3.0 - 2.0 * a + (1.0 + 4.0 * a - 4.0 * a * a).sqrt())
                } else if a < 2.0 {
                    0.125 * (5.0 - 2.0 * a - (-7.0 + 12.0 * a - 4.0 * a * a).max(0.0).sqrt())
                } else {
                    0.0
                }
            }
            Kernel::Roma3 => {
                if a <= 0.5 {
                    (1.0 + (1.0 - 3.0 * a * a).sqrt()) / 3.0
                } else if a < 1.5 {
                    let b = 1.0 - a;
                    (5.0 - 3.0 * a - (1.0 - 3.0 * b * b).max(0.0).sqrt()) / 6.0
                } else {
                    0.0
                }
            }
        }
    }

    /// The support of a point at grid coordinate `s` along one axis: the
    /// first node index and the weights $\phi(s - j)$ of the
    /// [`Kernel::support`] consecutive nodes $j$ (unused entries are zero).
    ///
    /// All the weights of a support share one square root. Peskin 4-point,
    /// with $d = s - \lfloor s\rfloor \in [0, 1)$ and
    /// $q = \sqrt{1 + 4d - 4d^2}$ (the radicand of each of the four nodes,
    /// at distances $1 + d$, $d$, $1 - d$, $2 - d$):
    /// $\tfrac18(3 - 2d - q,\ 3 - 2d + q,\ 1 + 2d + q,\ 1 + 2d - q)$.
    /// Roma 3-point, with $d = s - \operatorname{round}(s) \in [-\tfrac12, \tfrac12]$
    /// and $q = \sqrt{1 - 3d^2}$: $(\tfrac16(2 - 3d - q),\ \tfrac13(1 + q),\ \tfrac16(2 + 3d - q))$.
    #[inline]
    pub fn weights(self, s: f64) -> (i64, [f64; MAX_SUPPORT]) {
        match self {
            Kernel::Peskin4 => {
                let base = s.floor();
                let d = s - base;
                let q = (1.0 + 4.0 * d * (1.0 - d)).sqrt();
                let (a, b) = (3.0 - 2.0 * d, 1.0 + 2.0 * d);
                let w = [a - q, a + q, b + q, b - q].map(|v| 0.125 * v);
                (base as i64 - 1, w)
            }
            Kernel::Roma3 => {
                let centre = s.round();
                let d = s - centre;
                let q = (1.0 - 3.0 * d * d).max(0.0).sqrt();
                let w = [
                    (2.0 - 3.0 * d - q) / 6.0,
                    (1.0 + q) / 3.0,
                    (2.0 + 3.0 * d - q) / 6.0,
                    0.0,
                ];
                (centre as i64 - 1, w)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shifts() -> impl Iterator<Item = f64> {
        (0..=200).map(|k| -3.0 + 0.0371 * k as f64)
    }

    #[test]
    fn partition_of_unity_first_moment_and_square_sum() {
        for (kernel, square_sum) in [(Kernel::Peskin4, 0.375), (Kernel::Roma3, 0.5)] {
            for s in shifts() {
                let (first, w) = kernel.weights(s);
                let sum: f64 = w.iter().sum();
                let moment: f64 = (0..kernel.support())
                    .map(|m| (s - (first + m as i64) as f64) * w[m])
                    .sum();
                let sq: f64 = w.iter().map(|v| v * v).sum();
                assert!((sum - 1.0).abs() < 1e-13, "{kernel:?} s={s} sum={sum}");
                assert!(moment.abs() < 1e-13, "{kernel:?} s={s} moment={moment}");
                assert!((sq - square_sum).abs() < 1e-13, "{kernel:?} s={s} sq={sq}");
            }
        }
    }

    /// The one-root weights are the kernel's values at the support nodes.
    #[test]
    fn weights_are_the_kernel_at_the_support_nodes() {
        for kernel in [Kernel::Peskin4, Kernel::Roma3] {
            for s in shifts().chain([0.0, 0.5, -0.5, 1.5, 2.0 - 1e-12]) {
                let (first, w) = kernel.weights(s);
                for (m, &wm) in w.iter().enumerate() {
                    let exact = if m < kernel.support() {
                        kernel.phi(s - (first + m as i64) as f64)
                    } else {
                        0.0
                    };
                    assert!(
                        (wm - exact).abs() < 1e-15,
                        "{kernel:?} s={s} node {m}: {wm} vs {exact}"
                    );
                    assert!(wm > -1e-15, "{kernel:?} s={s} node {m}: {wm}");
                }
            }
        }
    }

    #[test]
    fn support_holds_every_nonzero_weight() {
        // nodes outside the returned window carry no weight
        for kernel in [Kernel::Peskin4, Kernel::Roma3] {
            for s in shifts() {
                let (first, _) = kernel.weights(s);
                for j in first - 3..first + 7 {
                    let inside = j >= first && j < first + kernel.support() as i64;
                    if !inside {
                        assert_eq!(kernel.phi(s - j as f64), 0.0, "{kernel:?} s={s} j={j}");
                    }
                }
            }
        }
    }

    #[test]
    fn kernels_are_continuous_and_peak_at_zero() {
        for kernel in [Kernel::Peskin4, Kernel::Roma3] {
            let mut prev = kernel.phi(-2.5);
            for k in 1..=5000 {
                let r = -2.5 + 1e-3 * k as f64;
                let v = kernel.phi(r);
                assert!((v - prev).abs() < 2e-3, "{kernel:?} jump at {r}");
                assert!(v <= kernel.phi(0.0) + 1e-15);
                prev = v;
            }
        }
        assert!((Kernel::Peskin4.phi(0.0) - 0.5).abs() < 1e-15);
        assert!((Kernel::Roma3.phi(0.0) - 2.0 / 3.0).abs() < 1e-15);
    }
}
