# MPI distribution of material points (placeholder until it has sources).
add_library(talus_mpm_parallel INTERFACE)
