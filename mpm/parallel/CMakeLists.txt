# MPI distribution of material points: cost partition along a space-filling curve,
# point migration, and the active-node sum of the replicated grid.
add_library(talus_mpm_parallel
  space_filling_curve.cpp
  cost_partition.cpp
  grid_reduction.cpp
  point_distribution.cpp
  step_sync.cpp
  parallel_keys.cpp
)
target_include_directories(talus_mpm_parallel PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_mpm_parallel PUBLIC talus_mpm MPI::MPI_CXX)
talus_warnings(talus_mpm_parallel)
