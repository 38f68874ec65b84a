# Benchmarks print figures; they are never run as tests.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/rve/CMakeLists.txt)
  add_subdirectory(rve)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/coupled/CMakeLists.txt)
  add_subdirectory(coupled)
endif()
