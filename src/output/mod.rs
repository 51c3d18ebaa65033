//! HDF5 + XDMF output (see output/README in the module docs).
