# mpm/: the explicit MPM solver. Never includes dem/.
add_library(talus_mpm INTERFACE)
