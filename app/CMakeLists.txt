# The talus executable. Each command's sources sit beside main.cpp.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_executable(talus
  main.cpp
  default_scene.cpp
  rve_command.cpp
  run_command.cpp
  run_driver.cpp
)
target_include_directories(talus PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(talus PRIVATE talus_scene talus_dem talus_dem_io talus_mpm talus_mpm_parallel talus_mpm_io talus_coupling CLI11::CLI11)
talus_warnings(talus)
