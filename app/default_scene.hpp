// The embedded default scene run by `talus` with no arguments.
#pragma once

namespace talus::app {
int default_command(int argc, char** argv);
}
