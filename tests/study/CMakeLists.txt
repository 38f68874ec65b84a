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
