# dem/: the adaptive periodic DEM RVE. Never includes mpm/ (text/: the number formatter).
# Core (no I/O headers): owned by the dem core.
add_library(talus_dem
  particles.cpp
  packing.cpp
  lattice.cpp
  epb_ghosts.cpp
  neighbour_list.cpp
  contact/contact_laws.cpp
  contact/contact_model.cpp
  contact_forces.cpp
  isa_dispatch.cpp
  integrator.cpp
  rve.cpp
  rve_guards.cpp
  rve_frame.cpp
  state_check.cpp
)
target_include_directories(talus_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_dem PUBLIC Eigen3::Eigen PRIVATE talus_text)
# sqrt without the errno branch (results unchanged, bitwise): -5 % instructions
# in the force loop (callgrind, bench_rve --packing, docs/benchmarks.md).
target_compile_options(talus_dem PRIVATE -fno-math-errno)
# The force loop's law pass is vectorised across contacts: its selects compute both
# sides (a division or sqrt on a lane whose result is dropped), which GCC if-converts
# only when FP operations may not trap. Nothing here unmasks FP exceptions, and the
# results are bitwise those of the scalar loop.
# Its vector kernels are compiled per ISA level (isa_dispatch.hpp) and must give the
# same bits on each: no FMA contraction (GCC contracts by default in C++; AVX-512 has
# FMA; without this flag ContactForcesIsa.Avx512GivesTheBaselineBits fails).
set_source_files_properties(contact_forces.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")
# The integrator's kick-drift kernel and wrap loop are dispatched the same way (no selects to
# if-convert in them: contraction off alone; IntegratorIsa fails at AVX-512 without it).
set_source_files_properties(integrator.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# The sanitized build compiles the vector levels' copies out (isa_dispatch.hpp: baseline
# only): under -O1 + ASan the three copies of contact_forces.cpp took ages to compile, and
# the Release suite's ContactForcesIsa is what checks them.
if(TALUS_SANITIZE)
  target_compile_definitions(talus_dem PUBLIC TALUS_ISA_BASELINE_ONLY)
endif()
talus_warnings(talus_dem)

# RVE state I/O (HDF5, VTK): the only dem files that see those headers.
add_subdirectory(io)
