# coupling/: RVE preparation, its keys and its HDF5 file.
add_executable(test_coupling
  test_preparation.cpp
)
# The test opens packing files with the HDF5 API itself (to corrupt them).
target_link_libraries(test_coupling PRIVATE talus_coupling talus_coupling_io talus_dem_io talus_hdf5 GTest::gtest_main)
talus_warnings(test_coupling)
gtest_discover_tests(test_coupling PROPERTIES TIMEOUT 300)
