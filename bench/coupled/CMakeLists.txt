# bench_point_rve: a coupled point's RVE (turning frame, a rollback mark per call);
# a program that prints figures, never a test. coupled_rates.py runs the whole scene.
add_executable(bench_point_rve bench_point_rve.cpp)
target_link_libraries(bench_point_rve PRIVATE talus_dem talus_coupling_io)
talus_warnings(bench_point_rve)
