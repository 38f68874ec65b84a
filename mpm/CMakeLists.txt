# mpm/: the explicit MPM solver. Never includes dem/.
add_library(talus_mpm
  material_points.cpp
  grid.cpp
  boundary.cpp
  shape_function.cpp
  shape/linear.cpp
  shape/ugimp.cpp
  shape/bspline2.cpp
  scheme.cpp
  material.cpp
  point_output.cpp
  materials/linear_elastic.cpp
  materials/drucker_prager.cpp
  solver.cpp
  grid_mode_guard.cpp
  point_generation.cpp
  scene_keys.cpp
  build_solver.cpp
)
target_include_directories(talus_mpm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_mpm PUBLIC Eigen3::Eigen talus_scene)
talus_warnings(talus_mpm)

# Parallel distribution and I/O (VTK, HDF5): the only mpm files that see MPI-I/O, VTK and HDF5 headers.
foreach(dir parallel io)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
