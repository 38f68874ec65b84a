include(GoogleTest)

# Precompiled GoogleTest and Eigen headers for the test programs of many files (their parse
# was a quarter of a sanitized test compile: tests/dem/test_state.cpp 15-16 s, 11.7 s with
# them precompiled, the header itself 10 s once): worth it for test_dem's 21 files and test_mpm's 14 (-19 % CPU
# in the sanitized build), not for test_coupling's 5 (-1 %). Off by default: ccache without
# sloppiness=pch_defines,time_macros does not cache such compiles. .ci/run turns it on.
option(TALUS_TEST_PCH "Precompile the test programs' common headers" OFF)
function(talus_test_pch target)
  if(TALUS_TEST_PCH)
    target_precompile_headers(${target} PRIVATE <gtest/gtest.h> <Eigen/Dense> <string> <vector>)
  endif()
endfunction()
add_subdirectory(scene)
foreach(dir dem dem_io mpm mpm_parallel coupling fuzz study)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

add_test(NAME scene_keys_reference_is_current
  COMMAND ${CMAKE_COMMAND} -DTALUS=$<TARGET_FILE:talus> -DDOC=${PROJECT_SOURCE_DIR}/docs/scene-keys.md
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_scene_keys_doc.cmake)
