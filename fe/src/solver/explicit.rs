//! Explicit dynamics (to come in this file).
