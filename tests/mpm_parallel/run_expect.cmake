# Runs COMMAND (a ;-list) and checks its exit code, its stderr, and that OUT_DIR
# (when given) was not created. Usage:
#   cmake -DCOMMAND=... -DEXPECT_CODE=2 -DEXPECT_STDERR=regex [-DOUT_DIR=dir] -P run_expect.cmake
if(OUT_DIR)
  file(REMOVE_RECURSE "${OUT_DIR}")
endif()
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "exit ${code}\nstdout:\n${out}\nstderr:\n${err}")
if(NOT "${code}" STREQUAL "${EXPECT_CODE}")
  message(FATAL_ERROR "expected exit code ${EXPECT_CODE}, got ${code}")
endif()
if(EXPECT_STDERR AND NOT err MATCHES "${EXPECT_STDERR}")
  message(FATAL_ERROR "stderr does not match '${EXPECT_STDERR}'")
endif()
if(OUT_DIR AND NO_OUTPUT AND EXISTS "${OUT_DIR}")
  message(FATAL_ERROR "bad input must write nothing, but ${OUT_DIR} exists")
endif()
