// Placeholder: the RVE command is written with the dem/ library.
#include <iostream>

#include "app/commands.hpp"

namespace talus::app {
const scene::Schema& rve_schema() {
  static const scene::Schema schema("RVE scenes (`talus rve`)");
  return schema;
}
int rve_command(const CommandArgs&) {
  std::cerr << "talus rve: not built yet\n";
  return 1;
}
}  // namespace talus::app
