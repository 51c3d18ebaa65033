//! Solvers: implicit quasi-static Newton ([`statics`]) and explicit central
//! difference dynamics ([`explicit`]), sharing the sparse linear algebra in
//! [`linear`] (orderings in [`ordering`]).

pub mod explicit;
pub mod linear;
pub mod ordering;
#[path = "static.rs"]
pub mod statics;
