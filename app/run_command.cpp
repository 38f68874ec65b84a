// Placeholder: the run command is written with the mpm/ library.
#include <iostream>

#include "app/commands.hpp"

namespace talus::app {
const scene::Schema& run_schema() {
  static const scene::Schema schema("MPM scenes (`talus run`)");
  return schema;
}
int run_command(const CommandArgs&) {
  std::cerr << "talus run: not built yet\n";
  return 1;
}
}  // namespace talus::app
