//! Run drivers.
