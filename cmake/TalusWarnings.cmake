# Warnings on for our own targets only (system headers stay quiet).
function(talus_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local
    # Scene keys are declared with designated initializers that name only what differs from the defaults.
    -Wno-missing-field-initializers
    # GCC 12 reports false -Wrestrict overlaps inside libstdc++'s std::string (GCC PR 105651).
    $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)
endfunction()
