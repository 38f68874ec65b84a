# -DTALUS_SANITIZE=ON: AddressSanitizer + UndefinedBehaviorSanitizer on every
# target (ours and the tests). UB aborts at once (-fno-sanitize-recover), so a
# finding fails its test instead of scrolling past. Every executable links
# sanitizer_defaults.cpp (default options; leak checks off for Open MPI), so the
# tests run under plain `ctest`, mpiexec included. .ci/run builds it as
#   cmake -B build-asan -DTALUS_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g"
# (-O1: asserts stay on and the tests stay fast enough).
option(TALUS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(TALUS_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    message(FATAL_ERROR "TALUS_SANITIZE needs GCC or Clang")
  endif()
  set(talus_sanitize_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_compile_options(${talus_sanitize_flags})
  add_link_options(${talus_sanitize_flags})
  # The hooks go into every executable (an object library linked to all targets
  # made after this point; static libraries that get a copy never pull it).
  add_library(talus_sanitizer_defaults OBJECT ${CMAKE_CURRENT_LIST_DIR}/sanitizer_defaults.cpp)
  link_libraries(talus_sanitizer_defaults)
endif()
