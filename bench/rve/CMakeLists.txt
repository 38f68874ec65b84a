# bench_rve: particle-steps per second of the seed 864 simple shear (a program that
# prints figures, never a test). compare_lammps.sh runs the same case in LAMMPS.
add_executable(bench_rve bench_rve.cpp)
target_link_libraries(bench_rve PRIVATE talus_dem talus_coupling_io)
talus_warnings(bench_rve)
