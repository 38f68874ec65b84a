# talus study: a two-configuration RVE sweep run by the real executable (seconds).
add_executable(test_study_command test_study_command.cpp)
target_include_directories(test_study_command PRIVATE ${PROJECT_SOURCE_DIR})  # tests/talus_process.hpp
target_link_libraries(test_study_command PRIVATE GTest::gtest_main)
target_compile_definitions(test_study_command PRIVATE TALUS_EXE="$<TARGET_FILE:talus>"
                                                      TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                      TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
add_dependencies(test_study_command talus)
talus_warnings(test_study_command)
gtest_discover_tests(test_study_command PROPERTIES TIMEOUT 300)

# The inertial-number warning's two causes, from inertial numbers computed in the test (milliseconds).
add_executable(test_inertial_number_warning test_inertial_number_warning.cpp ${PROJECT_SOURCE_DIR}/app/inertial_number_warning.cpp)
target_include_directories(test_inertial_number_warning PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(test_inertial_number_warning PRIVATE talus_text GTest::gtest_main)
talus_warnings(test_inertial_number_warning)
gtest_discover_tests(test_inertial_number_warning)
