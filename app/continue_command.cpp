#include "app/continue_command.hpp"

#include <algorithm>
#include <cctype>

#include "app/commands.hpp"

namespace talus::app {

std::string shell_word(const std::string& word) {
  const auto safe = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::string_view("/._-+=,:@%").find(c) != std::string::npos;
  };
  if (!word.empty() && std::all_of(word.begin(), word.end(), safe)) return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string continue_command(const std::string& command, const CommandArgs& args, const std::string& out,
                             const std::string& checkpoint) {
  std::string line = "talus " + command + " " + (args.scene.empty() ? std::string("<scene>") : shell_word(args.scene));
  for (const std::string& set : args.sets) line += " --set " + shell_word(set);
  return line + " --out " + shell_word(out) + " --restart " + shell_word(checkpoint);
}

}  // namespace talus::app
