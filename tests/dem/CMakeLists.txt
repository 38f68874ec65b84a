add_executable(test_dem
  test_packing.cpp
  test_contact_laws.cpp
  test_epb_ghosts.cpp
  test_slanted_cell.cpp
  test_two_spheres.cpp
  test_stress.cpp
  test_lattice_motion.cpp
  test_state.cpp
  test_simple_shear.cpp
  test_energy.cpp
  test_high_rate_guard.cpp
  test_lattice_rebase.cpp
)
target_link_libraries(test_dem PRIVATE talus_dem GTest::gtest_main)
talus_warnings(test_dem)
gtest_discover_tests(test_dem)
