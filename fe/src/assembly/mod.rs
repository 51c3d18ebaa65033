//! Assembly: the per-element kernel ([`local`]) and the global sparse
//! structure with colored parallel scatter ([`global`]).

pub mod global;
pub mod local;
