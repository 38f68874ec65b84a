# Bounded fuzzing of the scene and checkpoint loaders through the talus executable
# (test_fuzz.cpp says what is judged; TALUS_FUZZ_SEED / TALUS_FUZZ_COUNT for long runs).
add_executable(test_fuzz
  test_fuzz.cpp
  subprocess.cpp
  mutate_text.cpp
  mutate_hdf5.cpp
)
target_include_directories(test_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(test_fuzz PRIVATE talus_hdf5 GTest::gtest_main)
target_compile_definitions(test_fuzz PRIVATE TALUS_EXE="$<TARGET_FILE:talus>"
                                             TALUS_FUZZ_DIR="${CMAKE_CURRENT_BINARY_DIR}/cases")
add_dependencies(test_fuzz talus)
talus_warnings(test_fuzz)
gtest_discover_tests(test_fuzz TEST_PREFIX "fuzz." PROPERTIES TIMEOUT 300 LABELS fuzz)
