# Fails when docs/scene-keys.md differs from what `talus keys` generates from the
# declarations, so the reference and the validation can never drift apart.
execute_process(COMMAND ${TALUS} keys OUTPUT_VARIABLE generated RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "talus keys failed (${rc})")
endif()
file(READ ${DOC} committed)
if(NOT generated STREQUAL committed)
  message(FATAL_ERROR "docs/scene-keys.md is out of date: regenerate with `./build/talus keys --out docs/scene-keys.md`")
endif()
