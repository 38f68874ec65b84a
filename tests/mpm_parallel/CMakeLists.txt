# MPI tests of the MPM distribution and I/O, each run under 1, 2 and 3 ranks, plus
# end-to-end `talus run` checks: rank-count independence, restart continuity,
# ParaView pieces, bad input.
add_executable(test_mpm_parallel
  mpi_test_main.cpp
  test_distribution.cpp
  test_output.cpp
)
target_link_libraries(test_mpm_parallel PRIVATE talus_mpm talus_mpm_parallel talus_mpm_io GTest::gtest
  VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOParallelXML)
talus_warnings(test_mpm_parallel)
foreach(n 1 2 3)
  add_test(NAME mpm_parallel_unit_np${n} COMMAND ${TALUS_MPIEXEC} -n ${n} $<TARGET_FILE:test_mpm_parallel>)
  set_tests_properties(mpm_parallel_unit_np${n} PROPERTIES TIMEOUT 60 PROCESSORS ${n})
endforeach()

# ---- end-to-end runs of `talus run` on a small collapse (512 points, ~200 steps) ----
set(scene ${CMAKE_CURRENT_SOURCE_DIR}/small_collapse.toml)
set(runs ${CMAKE_CURRENT_BINARY_DIR}/runs)
# --overwrite: a fresh run refuses a directory holding an earlier run (ctest runs again).
function(talus_run_test name ranks)
  add_test(NAME mpm_run_${name} COMMAND ${TALUS_MPIEXEC} -n ${ranks} $<TARGET_FILE:talus> run ${scene}
           --out ${runs}/${name} --overwrite ${ARGN})
  set_tests_properties(mpm_run_${name} PROPERTIES TIMEOUT 120 PROCESSORS ${ranks} FIXTURES_SETUP run_${name})
endfunction()
talus_run_test(np1 1)
talus_run_test(np2 2)
talus_run_test(np3 3)
# Volumetric smoothing sums its nodal averages across ranks: 1 and 3 ranks must agree.
talus_run_test(smooth_np1 1 --set mpm.volumetric_smoothing=\"nodal\")
talus_run_test(smooth_np3 3 --set mpm.volumetric_smoothing=\"nodal\")
# Restart from the mid-run checkpoint (t = 0.05 s) of the 2-rank run, on 2 and on 3 ranks.
talus_run_test(restart_np2 2 --restart ${runs}/np2/checkpoint_00001.h5)
talus_run_test(restart_np3_from_np2 3 --restart ${runs}/np2/checkpoint_00001.h5)
set_tests_properties(mpm_run_restart_np2 mpm_run_restart_np3_from_np2 PROPERTIES FIXTURES_REQUIRED run_np2)
# A run stopped half-way (duration 0.05 s) and resumed from its final checkpoint to the scene's 0.1 s.
talus_run_test(stopped_np2 2 --set time.duration=0.05)
talus_run_test(resumed_np2 2 --restart ${runs}/stopped_np2/checkpoint_final.h5)
set_tests_properties(mpm_run_resumed_np2 PROPERTIES FIXTURES_REQUIRED run_stopped_np2)
# Numerical trouble: the column, placed near x_max, is thrown out through that free wall at
# step 31 (just after the re-balance of step 30); every rank must stop (exit 3). Under MUSL the
# healthy rank meets the failure inside a grid-sum hook of the step, under USL (the failure
# comes after the step's last grid sum) at the end-of-step agreement, after completing the step.
# For each: the same run with an interval checkpoint after every step (its last one is the
# state at the start of the failing step, which the trouble checkpoint must equal), and a
# restart from the trouble checkpoint (must fail again at the same step with the same message).
set(throw_out "--set;bodies.0.velocity=[40.0, 0.0];--set;boundary.x_max.type=\"free\";--set;bodies.0.min=[1.3, 0.0];--set;bodies.0.max=[1.7, 0.8]")
function(talus_trouble_test name args)
  add_test(NAME mpm_run_${name} COMMAND ${CMAKE_COMMAND}
    "-DCOMMAND=${TALUS_MPIEXEC};-n;2;$<TARGET_FILE:talus>;run;${scene};--out;${runs}/${name};${args}"
    -DEXPECT_CODE=3 "-DEXPECT_STDERR=stopped in step 31 .*left the grid" -DOUT_DIR=${runs}/${name}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_expect.cmake)  # OUT_DIR: removed first (no stale checkpoints)
  set_tests_properties(mpm_run_${name} PROPERTIES TIMEOUT 120 PROCESSORS 2 FIXTURES_SETUP run_${name} ${ARGN})
endfunction()
# Issue 12: a geostatic stage longer than the run is stated (the body is never released), not silent.
add_test(NAME mpm_run_geostatic_whole_run COMMAND ${CMAKE_COMMAND}
  "-DCOMMAND=$<TARGET_FILE:talus>;run;${scene};--out;${runs}/geostatic_whole_run;--set;geostatic.duration=0.5;--set;time.duration=0.02"
  -DEXPECT_CODE=0 "-DEXPECT_STDERR=geostatic.duration = 0.5 s is not shorter than time.duration = 0.02 s: the whole run is the geostatic stage, the body is never released"
  -DOUT_DIR=${runs}/geostatic_whole_run -P ${CMAKE_CURRENT_SOURCE_DIR}/run_expect.cmake)
set_tests_properties(mpm_run_geostatic_whole_run PROPERTIES TIMEOUT 120)
talus_trouble_test(trouble_np2 "${throw_out}")
talus_trouble_test(trouble_usl_np2 "${throw_out};--set;mpm.scheme=\"usl\"")
talus_trouble_test(trouble_every_step_np2 "${throw_out};--set;output.checkpoint_every=1e-9")
talus_trouble_test(trouble_usl_every_step_np2 "${throw_out};--set;mpm.scheme=\"usl\";--set;output.checkpoint_every=1e-9")
talus_trouble_test(trouble_restart_np2 "${throw_out};--restart;${runs}/trouble_np2/checkpoint_trouble.h5"
  FIXTURES_REQUIRED run_trouble_np2)
talus_trouble_test(trouble_usl_restart_np2
  "${throw_out};--set;mpm.scheme=\"usl\";--restart;${runs}/trouble_usl_np2/checkpoint_trouble.h5"
  FIXTURES_REQUIRED run_trouble_usl_np2)

# A 3D scene through `talus run` on 2 ranks (the elastic column, a few hundred steps):
# its .pvtu must list both pieces and read back whole (RunCompare.ThreeDimensionalRun).
add_test(NAME mpm_run_column3d_np2 COMMAND ${TALUS_MPIEXEC} -n 2 $<TARGET_FILE:talus> run
  ${PROJECT_SOURCE_DIR}/cases/validation/elastic_column_3d.toml --out ${runs}/column3d_np2 --overwrite
  --set time.duration=0.05 --set output.every=0.025)
set_tests_properties(mpm_run_column3d_np2 PROPERTIES TIMEOUT 120 PROCESSORS 2 FIXTURES_SETUP run_column3d_np2)

# ---- the same for RVE-backed points (MPM x DEM): one prepared packing for every run ----
set(rve_scene ${CMAKE_CURRENT_SOURCE_DIR}/small_rve_collapse.toml)
set(rve_packing ${runs}/rve_packing_sand.h5)
add_test(NAME mpm_run_rve_prepare COMMAND $<TARGET_FILE:talus> prepare ${rve_scene} --out ${rve_packing})
set_tests_properties(mpm_run_rve_prepare PROPERTIES TIMEOUT 120 FIXTURES_SETUP rve_packing)
# A fixed step (time.dt_max = 2.4e-4 s, below the CFL limit of >= 2.5e-4 s all run): every run takes
# the same steps and DEM substeps. The CFL step follows the points' velocities, so round-off can
# flip a discrete choice (the substeps n = ceil(dt / (s dt_DEM)) as dt drifts through a boundary, a
# landing step): with it, 1 vs 2 ranks on seed 3 differed by 1.04e-4 of the stress at the end
# (fixed step: 1.0e-7). The bounds are in test_run_compare.cpp.
function(talus_rve_run_test name ranks)
  add_test(NAME mpm_run_${name} COMMAND ${TALUS_MPIEXEC} -n ${ranks} $<TARGET_FILE:talus> run ${rve_scene}
           --out ${runs}/${name} --overwrite --set materials.0.rve.packing_file=\"${rve_packing}\"
           --set time.dt_max=2.4e-4 ${ARGN})
  set_tests_properties(mpm_run_${name} PROPERTIES TIMEOUT 300 PROCESSORS ${ranks} FIXTURES_SETUP run_${name}
                       FIXTURES_REQUIRED rve_packing)
endfunction()
talus_rve_run_test(rve_np1 1)
talus_rve_run_test(rve_np2 2)
talus_rve_run_test(rve_np3 3)
talus_rve_run_test(rve_restart_np2 2 --restart ${runs}/rve_np2/checkpoint_00001.h5)
set_tests_properties(mpm_run_rve_restart_np2 PROPERTIES FIXTURES_REQUIRED "rve_packing;run_rve_np2")

add_executable(test_mpm_run_compare test_run_compare.cpp)
target_link_libraries(test_mpm_run_compare PRIVATE talus_mpm_io GTest::gtest_main
  VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOParallelXML)
target_compile_definitions(test_mpm_run_compare PRIVATE TALUS_RUNS_DIR="${runs}")
talus_warnings(test_mpm_run_compare)
add_test(NAME mpm_run_compare COMMAND test_mpm_run_compare)
set_tests_properties(mpm_run_compare PROPERTIES TIMEOUT 60
  FIXTURES_REQUIRED "run_rve_np1;run_rve_np2;run_rve_np3;run_rve_restart_np2;run_np1;run_np2;run_np3;run_smooth_np1;run_smooth_np3;run_restart_np2;run_restart_np3_from_np2;run_resumed_np2;run_column3d_np2;run_trouble_np2;run_trouble_usl_np2;run_trouble_every_step_np2;run_trouble_usl_every_step_np2;run_trouble_restart_np2;run_trouble_usl_restart_np2")

# ---- bad input: non-zero exit, the key or file named, no output directory ----
function(talus_bad_input_test name code regex)
  add_test(NAME mpm_run_bad_${name} COMMAND ${CMAKE_COMMAND}
    "-DCOMMAND=${TALUS_MPIEXEC};-n;2;$<TARGET_FILE:talus>;run;${scene};--out;${runs}/bad_${name};${ARGN}"
    -DEXPECT_CODE=${code} "-DEXPECT_STDERR=${regex}" -DOUT_DIR=${runs}/bad_${name} -DNO_OUTPUT=ON
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_expect.cmake)
  set_tests_properties(mpm_run_bad_${name} PROPERTIES TIMEOUT 60 PROCESSORS 2)
endfunction()
talus_bad_input_test(range 2 "time\\.duration" --set time.duration=-1)
talus_bad_input_test(unknown_key 2 "parallel\\.rebalance_evry" --set parallel.rebalance_evry=3)
talus_bad_input_test(missing_restart 2 "nowhere\\.h5: no such file" --restart ${runs}/nowhere.h5)
talus_bad_input_test(garbage_restart 2 "small_collapse\\.toml: not an HDF5 file" --restart ${scene})
# One material point on two ranks: refused before anything is written (a rank without points would be a hole in the .pvtu).
talus_bad_input_test(fewer_points_than_ranks 2 "1 material points, fewer than the 2 MPI ranks"
  --set "bodies.0.max=[0.05, 0.05]" --set bodies.0.points_per_cell=1)
# A checkpoint restarted on another grid is refused, naming the key.
talus_bad_input_test(incompatible_restart 2 "key 'grid\\.cells': is \\[40, 21\\] but the restart file .* was written with \\[40, 20\\]"
  --restart ${runs}/np2/checkpoint_00001.h5 --set "grid.cells=[40, 21]")
# Every physics key is compared (not a hand-written list): a material constant too.
talus_bad_input_test(restart_other_material 2 "key 'materials\\.0\\.youngs_modulus': is 3e\\+06 but the restart file"
  --restart ${runs}/np2/checkpoint_00001.h5 --set materials.0.youngs_modulus=3e6)
# A finished run is refused (it used to run 0 steps, rewrite summary.json, duplicate .pvd entries).
talus_bad_input_test(restart_finished 2 "key 'time\\.duration': 0\\.1 s does not extend past the time"
  --restart ${runs}/np2/checkpoint_final.h5)
set_tests_properties(mpm_run_bad_incompatible_restart mpm_run_bad_restart_other_material mpm_run_bad_restart_finished
  PROPERTIES FIXTURES_REQUIRED run_np2)
# ---- hostile input (issue 6): each exits 2 naming the key or file and writes nothing ----
talus_bad_input_test(tiny_dt_max 2 "key 'time\\.dt_max': makes a run of 1e\\+299 steps.*never finish" --set time.dt_max=1e-300)
talus_bad_input_test(extreme_material 2 "key 'time\\.duration': makes a run of .*never finish"
  --set materials.0.youngs_modulus=1e300)
talus_bad_input_test(huge_grid 2 "key 'grid\\.cells': the grid of 1\\.00001e\\+12 nodes needs about 156 TB of memory"
  --set "grid.cells=[1000000, 1000000]")
# The scene's Drucker-Prager material made linear elastic: its friction angle is then a key of another type.
talus_bad_input_test(other_type_key 2 "small_collapse\\.toml:[0-9]+: key 'materials\\.0\\.friction_angle': belongs to type = drucker_prager only"
  --set materials.0.type=linear_elastic)
talus_bad_input_test(z_face_in_2d 2 "key 'boundary\\.z_min\\.type': belongs to grid\\.dimension = 3 only" --set boundary.z_min.type=fixed)
talus_bad_input_test(vertices_on_box 2 "key 'bodies\\.0\\.vertices': belongs to shape = polygon only"
  --set "bodies.0.vertices=[0, 0, 1, 0, 0, 1]")
talus_bad_input_test(reference_spelling 2 "by its index, e\\.g\\. 'materials\\.0\\.youngs_modulus'"
  "--set" "materials[].youngs_modulus=1e6")
talus_bad_input_test(usage_error 2 "--bogus" --bogus)
# Not a scene: a directory, a device, an empty file (each ran the defaults with exit 0 before).
function(talus_not_a_scene_test name target regex)
  add_test(NAME mpm_run_bad_${name} COMMAND ${CMAKE_COMMAND}
    "-DCOMMAND=$<TARGET_FILE:talus>;run;${target};--out;${runs}/bad_${name}"
    -DEXPECT_CODE=2 "-DEXPECT_STDERR=${regex}" -DOUT_DIR=${runs}/bad_${name} -DNO_OUTPUT=ON
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_expect.cmake)
endfunction()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/empty.toml "")
talus_not_a_scene_test(directory_scene ${CMAKE_CURRENT_SOURCE_DIR} "not a scene file \\(a directory\\)")
talus_not_a_scene_test(dev_null_scene /dev/null "not a scene file \\(not a regular file\\)")
talus_not_a_scene_test(empty_scene ${CMAKE_CURRENT_BINARY_DIR}/empty.toml "holds no keys")

# `talus run` end to end where a test needs more than an exit code: a used output
# directory and --overwrite, checkpoints edited to hold impossible clocks, SIGINT and
# SIGTERM (also under mpirun) ending a run with a checkpoint and the restart command.
string(REPLACE ";" " " mpiexec_line "${TALUS_MPIEXEC}")
add_executable(test_run_command test_run_command.cpp)
target_include_directories(test_run_command PRIVATE ${PROJECT_SOURCE_DIR})  # tests/talus_process.hpp
target_link_libraries(test_run_command PRIVATE talus_hdf5 GTest::gtest_main)
target_compile_definitions(test_run_command PRIVATE TALUS_EXE="$<TARGET_FILE:talus>" TALUS_MPIEXEC="${mpiexec_line}"
                                                    SMALL_COLLAPSE="${scene}")
add_dependencies(test_run_command talus)
talus_warnings(test_run_command)
gtest_discover_tests(test_run_command PROPERTIES TIMEOUT 120 PROCESSORS 2)

# The command-level hard cases of issue 12 (interrupts inside a long step, projections,
# refusals before anything is written or prepared), on the prepared packing above. End to end
# on the coupled scene (each run builds its RVEs): not built under TALUS_SANITIZE (.ci/run).
if(NOT TALUS_SANITIZE)
add_executable(test_run_hard_cases test_run_hard_cases.cpp)
target_include_directories(test_run_hard_cases PRIVATE ${PROJECT_SOURCE_DIR})  # tests/talus_process.hpp
target_link_libraries(test_run_hard_cases PRIVATE talus_hdf5 GTest::gtest_main)
target_compile_definitions(test_run_hard_cases PRIVATE TALUS_EXE="$<TARGET_FILE:talus>"
  TALUS_MPIEXEC="${mpiexec_line}" TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SMALL_COLLAPSE="${scene}"
  SMALL_RVE_COLLAPSE="${rve_scene}" RVE_PACKING="${rve_packing}")
add_dependencies(test_run_hard_cases talus)
talus_warnings(test_run_hard_cases)
gtest_discover_tests(test_run_hard_cases PROPERTIES TIMEOUT 300 PROCESSORS 2 FIXTURES_REQUIRED rve_packing)
endif()
