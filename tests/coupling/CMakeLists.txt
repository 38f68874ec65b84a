# coupling/: RVE preparation, its keys and its HDF5 file.
add_executable(test_coupling
  test_preparation.cpp
  test_dem_rve.cpp
  test_column.cpp
  test_effect_keys.cpp
  test_rve_sleep.cpp
  test_standing_layer.cpp
)
# The test opens packing files with the HDF5 API itself (to corrupt them).
target_link_libraries(test_coupling PRIVATE talus_coupling talus_coupling_io talus_dem_io talus_hdf5 GTest::gtest_main)
target_compile_definitions(test_coupling PRIVATE TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
talus_warnings(test_coupling)
gtest_discover_tests(test_coupling PROPERTIES TIMEOUT 300)

# Command-level test: the real executable.
add_executable(test_prepare_command test_prepare_command.cpp)
target_include_directories(test_prepare_command PRIVATE ${PROJECT_SOURCE_DIR})  # tests/talus_process.hpp
target_link_libraries(test_prepare_command PRIVATE talus_coupling_io GTest::gtest_main)
target_compile_definitions(test_prepare_command PRIVATE TALUS_EXE="$<TARGET_FILE:talus>"
                                                        TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_prepare_command talus)
talus_warnings(test_prepare_command)
# DefaultScene runs the whole default collapse (~3 min, the suite's longest test): a high COST
# starts these first under ctest -j, so it is not the tail (a fresh build has no timing history).
gtest_discover_tests(test_prepare_command PROPERTIES TIMEOUT 900 COST 1000)

# The element test end to end: talus run (prescribed motion) against talus rve.
add_executable(test_element_command test_element_command.cpp)
target_link_libraries(test_element_command PRIVATE GTest::gtest_main)
target_include_directories(test_element_command PRIVATE ${PROJECT_SOURCE_DIR})  # tests/talus_process.hpp
target_compile_definitions(test_element_command PRIVATE TALUS_EXE="$<TARGET_FILE:talus>"
                                                        TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_element_command talus)
talus_warnings(test_element_command)
gtest_discover_tests(test_element_command PROPERTIES TIMEOUT 600)

# Coupled checkpoints edited through the classes that wrote them, restarted by the real executable.
# End to end on the Release binary (each test prepares and runs a coupled scene): not built
# under TALUS_SANITIZE, whose pass runs the unit tests (.ci/run).
if(NOT TALUS_SANITIZE)
add_executable(test_coupled_restart test_coupled_restart.cpp)
target_include_directories(test_coupled_restart PRIVATE ${PROJECT_SOURCE_DIR})  # tests/talus_process.hpp
target_link_libraries(test_coupled_restart PRIVATE talus_coupling_io talus_hdf5 GTest::gtest_main)
target_compile_definitions(test_coupled_restart PRIVATE TALUS_EXE="$<TARGET_FILE:talus>"
                                                        TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_coupled_restart talus)
talus_warnings(test_coupled_restart)
# Its tests share one prepared base run in /tmp/talus_test_coupled_restart_<build>: one at a time.
gtest_discover_tests(test_coupled_restart PROPERTIES TIMEOUT 300 RESOURCE_LOCK coupled_restart_base)
endif()
