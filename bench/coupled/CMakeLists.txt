# bench_point_rve: a coupled point's RVE (turning frame, a rollback mark per call);
# a program that prints figures, never a test. coupled_rates.py runs the whole scene.
add_executable(bench_point_rve bench_point_rve.cpp)
target_link_libraries(bench_point_rve PRIVATE talus_dem talus_coupling_io)
talus_warnings(bench_point_rve)

# rve_step_response: the stress one slope RVE (tests/coupling/standing_layer.toml's material, or
# with `key=value` overrides) hands back for MPM steps of strain, monotone and alternating, at the
# steps of the 2, 1 and 0.5 cm grids (docs/studies/slope_1cm_growth.md); prints figures, never a test.
add_executable(rve_step_response rve_step_response.cpp)
target_link_libraries(rve_step_response PRIVATE talus_coupling talus_coupling_io)
target_include_directories(rve_step_response PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(rve_step_response PRIVATE TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
talus_warnings(rve_step_response)
