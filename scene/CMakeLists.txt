# Scene-key declarations, validation and the generated key reference.
add_library(talus_scene schema.cpp scene.cpp budget.cpp)
target_include_directories(talus_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_scene PUBLIC talus_text PRIVATE tomlplusplus::tomlplusplus)
talus_warnings(talus_scene)
