# RVE state I/O: HDF5 checkpoints and ParaView (.vtu/.pvd) output.
add_library(talus_dem_io INTERFACE)
