# MPM output: ParaView (.pvtu per output, one piece per rank; grid .vtr; .pvd series)
# and parallel-HDF5 checkpoints. The only mpm sources that see VTK and HDF5 headers.
add_library(talus_mpm_io
  vtk_output.cpp
  checkpoint.cpp
)
target_include_directories(talus_mpm_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_mpm_io
  PUBLIC MPI::MPI_CXX
  PRIVATE talus_hdf5_io talus_text VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOParallelXML VTK::ParallelMPI)
talus_warnings(talus_mpm_io)
