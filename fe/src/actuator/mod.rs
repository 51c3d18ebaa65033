//! Embedded actuators with orthotropic active strain (the seeds' thermal
//! analogy).
//!
//! An actuator is a centreline (a polyline in reference coordinates, with
//! the wall normal at each vertex) swept by a cross-section: circular
//! (cylindrical McKibben, 3DMcK) or flat $w\times t$ (flattened McKibben 2DMcK,
//! flat pleated PAM fPPAM). Its local frame at a point is
//!
//! - $\mathbf a_1$: the centreline tangent (axial),
//! - $\mathbf a_3$: the wall normal made orthogonal to $\mathbf a_1$ (transverse 2, the
//!   thickness direction of a flat actuator, transmural),
//! - $\mathbf a_2 = \mathbf a_3\times\mathbf a_1$ (transverse 1, the width direction, in the wall).
//!
//! Activation $a\in[0,1]$ ([`activation`]) prescribes the free strains
//! $\varepsilon_i(a) = s\,a\,\varepsilon_i^{full}$ (per-actuator scale $s$; $s = 0$ switches
//! it off), i.e. the active deformation $\mathbf F_a = \mathrm{diag}(1+\varepsilon_1, 1+\varepsilon_2,
//! 1+\varepsilon_3)$ in the local frame. The element kernel
//! ([`crate::assembly::local`]) evaluates the actuator's law at $\mathbf F_e = \mathbf F\mathbf F_a^{-1}$.
//!
//! Membership ([`embed`]): every Gauss point of the hexahedral mesh owns one
//! octant of its element; the fraction $\phi$ of that octant inside the
//! actuator is counted on $m^3$ sub-points, and the Gauss point's frame is the
//! actuator frame at its closest centreline point. So the actuator is
//! resolved by the quadrature to $1/(2m)$ of an element, and converges as
//! the mesh is refined (see the convergence test). A partly filled point
//! ($0<\phi<1$) mixes the two phases' energies (iso-strain) and takes the
//! axial free strain in full but the transverse ones times $\phi$: the point
//! then carries the actuator's axial force $\phi A_{qp} E\varepsilon = A E\varepsilon$ and
//! displaces the actuator's transverse volume, not the whole point's; a
//! fully resolved point ($\phi = 1$) is the plain actuator.

pub mod activation;
pub mod embed;
pub mod lv;

use crate::error::{FeError, check_finite, check_positive, check_range};
use crate::material::MaterialSpec;

pub use activation::ActivationHistory;
pub use embed::{ActuatorVolume, EmbedReport, embed_actuators};

/// Actuator cross-section (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CrossSection {
    /// Cylindrical McKibben.
    Circular { diameter_m: f64 },
    /// Flat actuator: `width_m` along transverse 1 (in the wall), `thickness_m`
    /// along transverse 2 (transmural).
    Flat { width_m: f64, thickness_m: f64 },
}

impl CrossSection {
    /// Cross-section area [m^2].
    pub fn area(&self) -> f64 {
        match *self {
            CrossSection::Circular { diameter_m } => {
                0.25 * std::f64::consts::PI * diameter_m * diameter_m
            }
            CrossSection::Flat {
                width_m,
                thickness_m,
            } => width_m * thickness_m,
        }
    }
    /// Largest distance of a cross-section point from the centreline [m].
    pub fn outer_radius(&self) -> f64 {
        match *self {
            CrossSection::Circular { diameter_m } => 0.5 * diameter_m,
            CrossSection::Flat {
                width_m,
                thickness_m,
            } => 0.5 * width_m.hypot(thickness_m),
        }
    }
    /// True if the offset (d1 along transverse 1, d2 along transverse 2) is inside.
    #[inline]
    pub fn contains(&self, d1: f64, d2: f64) -> bool {
        match *self {
            CrossSection::Circular { diameter_m } => {
                d1 * d1 + d2 * d2 <= 0.25 * diameter_m * diameter_m
            }
            CrossSection::Flat {
                width_m,
                thickness_m,
            } => d1.abs() <= 0.5 * width_m && d2.abs() <= 0.5 * thickness_m,
        }
    }
    fn validate(&self) -> Result<(), FeError> {
        match *self {
            CrossSection::Circular { diameter_m } => {
                check_positive("diameter_m", diameter_m)?;
            }
            CrossSection::Flat {
                width_m,
                thickness_m,
            } => {
                check_positive("width_m", width_m)?;
                check_positive("thickness_m", thickness_m)?;
            }
        }
        Ok(())
    }
}

/// Free (unconstrained) strains at full activation, engineering strain
/// $\Delta l / l_0$ along (axial, transverse 1, transverse 2). A contracting
/// actuator has `axial < 0` and positive transverse strains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeStrain {
    pub axial: f64,
    pub transverse_1: f64,
    pub transverse_2: f64,
}

/// An actuator type: linear-elastic material (small-strain constants, see
/// [`MaterialSpec::NeoHookeanFromYoungs`]), cross-section and free strains.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorType {
    pub name: String,
    pub material: MaterialSpec,
    pub cross_section: CrossSection,
    pub free_strain: FreeStrain,
}

impl ActuatorType {
    pub fn validate(&self) -> Result<(), FeError> {
        self.material.validate()?;
        self.cross_section.validate()?;
        for (name, v) in [
            ("free_strain.axial", self.free_strain.axial),
            ("free_strain.transverse_1", self.free_strain.transverse_1),
            ("free_strain.transverse_2", self.free_strain.transverse_2),
        ] {
            check_range(
                name,
                v,
                -0.9,
                5.0,
                false,
                true,
                "in (-0.9, 5] (engineering strain)",
            )?;
        }
        Ok(())
    }
}

/// One placed actuator.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    pub name: String,
    pub kind: ActuatorType,
    /// Centreline vertices [m] (reference configuration), at least 2.
    pub centreline: Vec<[f64; 3]>,
    /// Closed loop (ring): the last vertex connects to the first.
    pub closed: bool,
    /// Wall normal (transmural, outward) at each vertex.
    pub wall_normal: Vec<[f64; 3]>,
    /// Activation multiplier: 0 = switched off (pathology), 1 = nominal.
    pub scale: f64,
}

impl Actuator {
    pub fn validate(&self) -> Result<(), FeError> {
        self.kind.validate()?;
        if self.centreline.len() < 2 || self.wall_normal.len() != self.centreline.len() {
            return Err(FeError::WrongLength {
                name: "actuator centreline / wall_normal",
                got: self.wall_normal.len().min(self.centreline.len()),
                expected: self.centreline.len().max(2),
            });
        }
        for p in self.centreline.iter().chain(&self.wall_normal) {
            for &c in p {
                check_finite("actuator centreline coordinate", c)?;
            }
        }
        check_range(
            "actuator scale",
            self.scale,
            0.0,
            10.0,
            true,
            true,
            "in [0, 10]",
        )?;
        Ok(())
    }

    /// Centreline length [m].
    pub fn length(&self) -> f64 {
        let n = self.centreline.len();
        let segs = if self.closed { n } else { n - 1 };
        (0..segs)
            .map(|i| {
                let (a, b) = (self.centreline[i], self.centreline[(i + 1) % n]);
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
            })
            .sum()
    }

    /// Free strains at activation `a` (after the actuator's own scale).
    pub fn free_strain_at(&self, a: f64) -> [f64; 3] {
        let f = self.kind.free_strain;
        let s = self.scale * a;
        [s * f.axial, s * f.transverse_1, s * f.transverse_2]
    }
}
