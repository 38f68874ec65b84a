# Warnings on for our own targets only (system headers stay quiet).
function(talus_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local
    # Scene keys are declared with designated initializers that name only what differs from the defaults.
    -Wno-missing-field-initializers)
endfunction()
