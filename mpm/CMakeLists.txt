# mpm/: the explicit MPM solver. Never includes dem/.
# Core library (owned by the mpm core); placeholder until it has sources.
add_library(talus_mpm INTERFACE)

# Parallel distribution and I/O (VTK, HDF5): the only mpm files that see MPI-I/O, VTK and HDF5 headers.
foreach(dir parallel io)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
