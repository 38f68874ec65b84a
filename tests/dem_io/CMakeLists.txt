# RVE state I/O (HDF5 restart, ParaView files) and the `talus rve` command.
add_executable(test_dem_io
  test_rve_hdf5.cpp
  test_rve_vtk.cpp
)
# The tests open files with the HDF5 and VTK APIs themselves (to corrupt them,
# and to read back with VTK's own reader).
target_link_libraries(test_dem_io PRIVATE talus_dem_io talus_hdf5 VTK::CommonCore VTK::CommonDataModel VTK::IOXML
                                          GTest::gtest_main)
talus_warnings(test_dem_io)
gtest_discover_tests(test_dem_io)

# Command-level tests: run the real executable on the seed scenes.
add_executable(test_rve_command test_rve_command.cpp)
target_include_directories(test_rve_command PRIVATE ${PROJECT_SOURCE_DIR})  # tests/talus_process.hpp
target_link_libraries(test_rve_command PRIVATE talus_dem_io VTK::CommonCore VTK::CommonDataModel VTK::IOXML
                                               GTest::gtest_main)
target_compile_definitions(test_rve_command PRIVATE TALUS_EXE="$<TARGET_FILE:talus>"
                                                    TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_rve_command talus)
talus_warnings(test_rve_command)
gtest_discover_tests(test_rve_command PROPERTIES TIMEOUT 120)
