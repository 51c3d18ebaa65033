//! Finite elements.
//!
//! Systole uses one solid element: the 8-node trilinear hexahedron with the
//! Q1/P0 mean-dilatation treatment of the volumetric energy
//! (Nagtegaal, Parks and Rice 1974; Simo, Taylor and Pister 1985). See
//! [`hex8`] for the formulation and why it was chosen.

pub mod hex8;
pub mod quad4;
