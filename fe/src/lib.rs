//! Large-deformation finite elements for soft, nearly incompressible solids
//! with embedded actuators. Knows nothing of fluids: the coupling passes
//! surface tractions in and reads surface positions and velocities out.
