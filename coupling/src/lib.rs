//! Two-way immersed-boundary coupling of the `lbm` fluid and the `fe`
//! structure: valve and aortic model, tracer particles, WSS/TAWSS, metrics.
