# coupling/ tests: the dem_rve material through the MPM interface, RVE preparation.
add_executable(test_coupling
  test_dem_rve.cpp
)
target_link_libraries(test_coupling PRIVATE talus_coupling GTest::gtest_main)
target_compile_definitions(test_coupling PRIVATE TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
talus_warnings(test_coupling)
gtest_discover_tests(test_coupling DISCOVERY_TIMEOUT 30)
