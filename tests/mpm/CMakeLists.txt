# MPM core tests (serial). Regression scenes read from cases/ in the source tree.
add_executable(test_mpm
  test_shape_functions.cpp
  test_transfer.cpp
  test_materials.cpp
  test_material_points.cpp
  test_scene_build.cpp
  test_validation.cpp
  test_boundary.cpp
  test_step_failure.cpp
  test_geostatic.cpp
  test_prescribed_motion.cpp
  test_point_output.cpp
  test_scene_keys.cpp
  test_volume_guard.cpp
  test_volumetric_smoothing.cpp
  test_step_schedule.cpp
  test_grid_mode_guard.cpp
)
target_link_libraries(test_mpm PRIVATE talus_mpm GTest::gtest_main)
target_compile_definitions(test_mpm PRIVATE TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
talus_warnings(test_mpm)
talus_test_pch(test_mpm)
gtest_discover_tests(test_mpm DISCOVERY_TIMEOUT 30)
