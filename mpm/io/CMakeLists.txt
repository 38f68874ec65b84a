# MPM output (VTK .pvtu/.pvd) and HDF5 checkpoints (placeholder until it has sources).
add_library(talus_mpm_io INTERFACE)
