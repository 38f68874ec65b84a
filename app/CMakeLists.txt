# The talus executable. Each command's sources sit beside main.cpp.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_executable(talus
  main.cpp
  default_scene.cpp
  rve_command.cpp
  rve_continuation.cpp
  rve_scene.cpp
  prepare_command.cpp
  run_command.cpp
  run_driver.cpp
  rve_point_output.cpp
  rve_stress_csv.cpp
  rve_summary.cpp
  inertial_number_warning.cpp
  interrupt.cpp
  continue_command.cpp
  json_text.cpp
  rve_memory.cpp
  duration_text.cpp
  output_directory.cpp
  study_command.cpp
  study_plan.cpp
)
target_include_directories(talus PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
# The default scene is the file in cases/, embedded (re-configured when it changes).
set(default_scene_file ${PROJECT_SOURCE_DIR}/cases/collapse/column_2d.toml)
file(READ ${default_scene_file} TALUS_DEFAULT_SCENE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${default_scene_file})
configure_file(default_scene_text.hpp.in ${PROJECT_BINARY_DIR}/app/default_scene_text.hpp @ONLY)
target_link_libraries(talus PRIVATE talus_scene talus_dem talus_dem_io talus_mpm talus_mpm_parallel talus_mpm_io talus_coupling talus_coupling_io CLI11::CLI11
                                    tomlplusplus::tomlplusplus)
# talus study finds scripts/ beside the executable's tree, or here.
target_compile_definitions(talus PRIVATE TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
talus_warnings(talus)
