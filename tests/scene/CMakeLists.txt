add_executable(test_scene test_scene.cpp)
target_link_libraries(test_scene PRIVATE talus_scene GTest::gtest_main)
talus_warnings(test_scene)
gtest_discover_tests(test_scene)
