// The command printed after SIGINT/SIGTERM: followed verbatim, it continues the same
// run in the same folder (same scene, same --set values, --out, --restart).
#pragma once

#include <string>

namespace talus::app {

struct CommandArgs;

// `word` as one POSIX shell word: as it is when it holds only safe characters
// (letters, digits, / . _ - + = , : @ %), else in single quotes.
std::string shell_word(const std::string& word);

// "talus <command> SCENE --set '...' ... --out DIR --restart FILE": continues the run
// writing into `out` from `checkpoint`.
std::string continue_command(const std::string& command, const CommandArgs& args, const std::string& out,
                             const std::string& checkpoint);

}  // namespace talus::app
