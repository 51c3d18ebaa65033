//! Lattice Boltzmann LES fluid solver (D3Q19/D3Q27, WALE subgrid model) on a
//! uniform Cartesian grid. Knows nothing of solids: immersed-boundary forcing
//! arrives as a per-cell body-force field.
