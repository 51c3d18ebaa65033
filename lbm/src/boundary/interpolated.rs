//! Interpolated bounce-back on curved walls (Bouzidi, Firdaouss and
//! Lallemand 2001, Phys. Fluids 13, 3452, the linear scheme) with the
//! momentum-exchange force of Wen et al. 2014 (J. Comput. Phys. 266, 161).
//!
//! A *link* joins a fluid node $\mathbf x_f$ to a solid node $\mathbf x_f + \mathbf c_i$
//! of an obstacle that keeps its analytic shape; the wall cuts it at the
//! fraction $q \in [0, 1]$ of its length from $\mathbf x_f$. The population that
//! re-enters $\mathbf x_f$ after the collision at $t$ is, with
//! $b_i = 2 w_i\,\rho_0\,\mathbf c_i\cdot\mathbf u_w / c_s^2$ the moving-wall term ($\rho_0 = 1$),
//! $$f_{\bar i}(\mathbf x_f, t+1) = 2q\,f^*_i(\mathbf x_f) + (1 - 2q)\,f^*_i(\mathbf x_f - \mathbf c_i) - b_i \qquad q < \tfrac12,$$
//! $$f_{\bar i}(\mathbf x_f, t+1) = \frac{1}{2q}\,f^*_i(\mathbf x_f) + \frac{2q - 1}{2q}\,f^*_{\bar i}(\mathbf x_f) - \frac{b_i}{2q} \qquad q \ge \tfrac12.$$
//! Both weights lie in $[0, 1]$, and $q = \tfrac12$ is half-way bounce-back. Where
//! $q < \tfrac12$ and $\mathbf x_f - \mathbf c_i$ is solid too (a gap of one node), the
//! link falls back to half-way bounce-back. The weights sum to one and
//! $w_i = w_{\bar i}$, so the formulas hold as they stand for the shifted
//! populations $f - w$ the solver stores.
//!
//! The momentum given to the wall by a link in one step, Galilean
//! invariant for a moving wall (Wen et al.), is
//! $$\Delta\mathbf P = (\mathbf c_i - \mathbf u_w)\,f^*_i(\mathbf x_f) - (\mathbf c_{\bar i} - \mathbf u_w)\,f_{\bar i}(\mathbf x_f, t+1).$$
//!
//! **Where it runs.** The sweep ([`crate::kernel`]) knows nothing of this: it
//! applies half-way bounce-back on every wall link. This stage runs after
//! each sweep and replaces, on the links of curved obstacles, the half-way
//! value by the interpolated one. In the AA pattern the re-entering
//! population of a link sits in slot $\bar i$ of $\mathbf x_f$ after either
//! parity (after an even step the next odd step still adds the kernel's
//! moving-wall term to it, so the stage stores the value less that term);
//! the post-collision values it needs are read where the parity left them
//! (see [`InterpolatedWalls::apply`]). All new values are computed before any
//! is written, since a node between two walls reads the slot the opposite
//! link writes. The kernel's momentum for these obstacles counts the
//! half-way values and is replaced by the one summed here.

use crate::kernel::{MAX_OBSTACLES, ObstacleMomentum};
use crate::lattice::{CF, OPP, W};
use crate::real::Storage;

/// No node (a solid or outside neighbour).
const NONE: usize = usize::MAX;

/// One fluid-to-wall link of a curved obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// The fluid node $\mathbf x_f$.
    pub cell: usize,
    /// Direction $i$ from $\mathbf x_f$ into the wall.
    pub dir: usize,
    /// Wall distance as a fraction of the link.
    pub q: f64,
    /// Obstacle of the solid node $\mathbf x_f + \mathbf c_i$.
    pub obstacle: u8,
    /// $\mathbf x_f - \mathbf c_i$ if it is a fluid node, else [`usize::MAX`].
    pub behind: usize,
    /// Obstacle of $\mathbf x_f - \mathbf c_i$ when that node is solid.
    pub behind_obstacle: u8,
}

/// The links of every curved obstacle, and the scratch of one pass.
#[derive(Debug, Clone, Default)]
pub struct InterpolatedWalls {
    links: Vec<Link>,
    values: Vec<f64>,
    /// Obstacles whose walls are interpolated.
    curved: [bool; MAX_OBSTACLES],
}

impl InterpolatedWalls {
    /// Links as found by the geometry; `behind` is [`usize::MAX`] where
    /// $\mathbf x_f - \mathbf c_i$ is not a fluid node.
    pub fn new(links: Vec<Link>) -> Self {
        let mut curved = [false; MAX_OBSTACLES];
        for l in &links {
            curved[l.obstacle as usize] = true;
        }
        InterpolatedWalls {
            values: vec![0.0; links.len()],
            links,
            curved,
        }
    }

    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Whether obstacle `id` has interpolated links (its momentum comes from here).
    pub fn is_curved(&self, id: usize) -> bool {
        self.curved.get(id).copied().unwrap_or(false)
    }

    /// Replace the half-way values of the sweep just done (`odd`: its
    /// parity) by the interpolated ones; returns the momentum given to each
    /// obstacle by its links in this step (lattice units).
    ///
    /// Where the values are, for a link $(\mathbf x_f, i)$ with
    /// $\mathbf x_b = \mathbf x_f - \mathbf c_i$, after an even step: $f^*_i(\mathbf x_f)$ in slot $\bar i$ of
    /// $\mathbf x_f$, $f^*_{\bar i}(\mathbf x_f)$ in slot $i$ of $\mathbf x_f$, $f^*_i(\mathbf x_b)$ in slot $\bar i$ of $\mathbf x_b$;
    /// after an odd step: $f^*_i(\mathbf x_f) - b_i$ in slot $\bar i$ of $\mathbf x_f$ (bounced by the
    /// sweep), $f^*_i(\mathbf x_b)$ streamed to slot $i$ of $\mathbf x_f$, $f^*_{\bar i}(\mathbf x_f)$ streamed to
    /// slot $\bar i$ of $\mathbf x_b$, or bounced to slot $i$ of $\mathbf x_f$ if $\mathbf x_b$ is solid.
    pub fn apply<T: Storage>(
        &mut self,
        pops: &mut [T],
        n: usize,
        odd: bool,
        wall_velocity: &[[f64; 3]; MAX_OBSTACLES],
    ) -> ObstacleMomentum {
        let mut momentum = [[0.0; 3]; MAX_OBSTACLES];
        let wall_term = |i: usize, o: u8| {
            let u = wall_velocity[o as usize];
            6.0 * W[i] * (CF[i][0] * u[0] + CF[i][1] * u[1] + CF[i][2] * u[2])
        };
        let get = |s: usize| pops[s].to_f64();
        for (l, value) in self.links.iter().zip(self.values.iter_mut()) {
            let (i, ib, x) = (l.dir, OPP[l.dir], l.cell);
            let b = wall_term(i, l.obstacle);
            let stored = get(ib * n + x);
            let out = if odd { stored + b } else { stored };
            let back = if l.q < 0.5 {
                if l.behind == NONE {
                    out - b
                } else {
                    let behind = if odd {
                        get(i * n + x)
                    } else {
                        get(ib * n + l.behind)
                    };
                    2.0 * l.q * out + (1.0 - 2.0 * l.q) * behind - b
                }
            } else {
                let opposite = if !odd {
                    get(i * n + x)
                } else if l.behind != NONE {
                    get(ib * n + l.behind)
                } else {
                    get(i * n + x) + wall_term(ib, l.behind_obstacle)
                };
                (out + (2.0 * l.q - 1.0) * opposite - b) / (2.0 * l.q)
            };
            // the next odd sweep adds the moving-wall term -b to slot ib
            *value = if odd { back } else { back + b };
            let u = wall_velocity[l.obstacle as usize];
            // shifted populations: f = f~ + w_i on both sides
            let (f_out, f_in) = (out + W[i], back + W[i]);
            for a in 0..3 {
                momentum[l.obstacle as usize][a] +=
                    (CF[i][a] - u[a]) * f_out - (CF[ib][a] - u[a]) * f_in;
            }
        }
        for (l, &v) in self.links.iter().zip(&self.values) {
            pops[OPP[l.dir] * n + l.cell] = T::from_f64(v);
        }
        momentum
    }
}
