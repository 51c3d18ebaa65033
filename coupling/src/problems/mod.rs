//! Verification problems of the coupling, run by `systole validate` and,
//! at CI size, by the tests.

pub mod ib_poiseuille;
