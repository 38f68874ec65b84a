include(GoogleTest)
add_subdirectory(scene)
foreach(dir dem dem_io mpm mpm_parallel coupling fuzz study)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

add_test(NAME scene_keys_reference_is_current
  COMMAND ${CMAKE_COMMAND} -DTALUS=$<TARGET_FILE:talus> -DDOC=${PROJECT_SOURCE_DIR}/docs/scene-keys.md
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_scene_keys_doc.cmake)
