# coupling/: joins dem/ and mpm/: the RVE scene keys both commands read, the
# RVE-backed MPM material (dem_rve), RVE preparation.
add_library(talus_coupling
  rve_keys.cpp
  rve_effects.cpp
  rve_sleep.cpp
  rve_state_bytes.cpp
  dem_rve_keys.cpp
  dem_rve_material.cpp
  preparation_keys.cpp
  rve_preparation.cpp
  prepared_packing_check.cpp
)
target_include_directories(talus_coupling PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_coupling PUBLIC talus_dem talus_mpm talus_scene)
talus_warnings(talus_coupling)

add_subdirectory(io)
