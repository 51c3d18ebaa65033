//! Velocity and pressure boundaries by non-equilibrium extrapolation
//! (Guo, Zheng and Shi 2002, Chinese Physics 11, 366).
//!
//! A boundary node $\mathbf x_b$ on a domain face takes, before each step,
//! $$f_i(\mathbf x_b) = f^{eq}_i(\rho_b, \mathbf u_b) + \big(f_i(\mathbf x_f) - f^{eq}_i(\rho_f, \mathbf u_f)\big)$$
//! from its inward neighbour $\mathbf x_f$, then collides and streams like any
//! fluid node. A velocity boundary sets $\mathbf u_b$ and takes $\rho_b = \rho_f$;
//! a pressure boundary sets $\rho_b = 1 + p_b/c_s^2$ (lattice) and takes
//! $\mathbf u_b = \mathbf u_f$. The scheme is second-order accurate. Values can
//! change between steps ([`crate::Fluid::set_open_boundary_scale`],
//! [`crate::Fluid::set_open_boundary_pressure`]).

/// A face of the box.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Face {
    XMin,
    XMax,
    YMin,
    YMax,
    ZMin,
    ZMax,
}

impl Face {
    /// Axis index and whether it is the high face.
    pub fn axis_side(self) -> (usize, bool) {
        match self {
            Face::XMin => (0, false),
            Face::XMax => (0, true),
            Face::YMin => (1, false),
            Face::YMax => (1, true),
            Face::ZMin => (2, false),
            Face::ZMax => (2, true),
        }
    }
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum OpenKind {
    /// Prescribed velocity: `profile[k]` (lattice) times a time-varying scale.
    Velocity { profile: Vec<[f64; 3]>, scale: f64 },
    /// Prescribed pressure relative to the reference, lattice units.
    Pressure { pressure: f64 },
}

/// One open boundary: its nodes and their inward neighbours.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenBoundary {
    pub face: Face,
    pub kind: OpenKind,
    /// (boundary node, inward neighbour) cell indices.
    pub nodes: Vec<(usize, usize)>,
}
