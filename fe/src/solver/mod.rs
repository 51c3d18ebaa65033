//! Solvers: implicit quasi-static Newton ([`statics`]) and explicit central
//! difference dynamics ([`explicit`]), sharing the sparse linear algebra in
//! [`linear`].

pub mod explicit;
pub mod linear;
#[path = "static.rs"]
pub mod statics;
