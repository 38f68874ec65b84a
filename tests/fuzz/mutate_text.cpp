#include "tests/fuzz/mutate_text.hpp"

#include <array>
#include <sstream>
#include <vector>

namespace talus::fuzz {
namespace {

// Values nobody should be able to run with, or of the wrong type. Kept away from
// large-but-valid numbers: a valid run must stay short (a slow run would read as a hang).
constexpr std::array kHostileValues = {
    "nan", "-nan", "inf", "-inf", "1e308", "-1e308", "1e-308", "-1e-308", "-1", "0", "-0.0",
    "9223372036854775807", "-9223372036854775808", "18446744073709551616", "4294967297",
    "\"\"", "\"text\"", "true", "[]", "[1.0]", "[1.0, 2.0, 3.0, 4.0]", "[[1.0]]", "[nan, inf]",
    "{}", "{ a = 1 }", "1979-05-27", "0x7fffffff", "'literal'", "[\"a\", 1]", "[[0.0, 0.0, 0.5], [0.0, 0.0, 0.0]]"};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

// Indices of lines holding `key = value`.
std::vector<std::size_t> assignments(const std::vector<std::string>& lines) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (lines[i].find('=') != std::string::npos && lines[i].find('#') != 0) out.push_back(i);
  return out;
}

std::string flip_bits(std::string s, Rng& rng, std::string& log) {
  if (s.empty()) return s;
  const std::size_t flips = 1 + pick(rng, 8);
  for (std::size_t k = 0; k < flips; ++k) {
    const std::size_t at = pick(rng, s.size());
    const int bit = static_cast<int>(pick(rng, 8));
    s[at] = static_cast<char>(s[at] ^ (1 << bit));
    log += "  bit " + std::to_string(bit) + " of byte " + std::to_string(at) + " flipped\n";
  }
  return s;
}

std::string truncate(const std::string& s, Rng& rng, std::string& log) {
  const std::size_t at = pick(rng, s.size() + 1);
  log += "  truncated to " + std::to_string(at) + " of " + std::to_string(s.size()) + " bytes\n";
  return s.substr(0, at);
}

// Resizes the array of an assignment line: its last element dropped or repeated, emptied or nested.
bool resize_array(std::string& line, Rng& rng, std::string& log) {
  const auto open = line.find('['), close = line.rfind(']');
  if (open == std::string::npos || close == std::string::npos || close < open || line.find('=') > open) return false;
  std::string body = line.substr(open + 1, close - open - 1);
  switch (pick(rng, 4)) {
    case 0: {
      const auto comma = body.rfind(',');
      body = comma == std::string::npos ? "" : body.substr(0, comma);
      break;
    }
    case 1: {  // the last element repeated
      const auto comma = body.rfind(',');
      body += body.empty() ? "1.0" : ", " + body.substr(comma == std::string::npos ? 0 : comma + 1);
      break;
    }
    case 2: body = ""; break;
    default: body = "[" + body + "]"; break;
  }
  line = line.substr(0, open + 1) + body + line.substr(close);
  log += "  array resized: " + line + "\n";
  return true;
}

std::string mutate_lines(const std::string& text, Rng& rng, std::string& log) {
  std::vector<std::string> lines = lines_of(text);
  const auto assigned = assignments(lines);
  if (lines.empty() || assigned.empty()) return flip_bits(text, rng, log);
  const std::size_t i = assigned[pick(rng, assigned.size())];
  std::string& line = lines[i];
  switch (pick(rng, 6)) {
    case 0:
    case 1: {  // value replaced (twice as likely: the richest mutation)
      line = line.substr(0, line.find('=') + 1) + " " + kHostileValues[pick(rng, kHostileValues.size())];
      log += "  line " + std::to_string(i + 1) + " set to: " + line + "\n";
      break;
    }
    case 2:
      if (!resize_array(line, rng, log)) return mutate_lines(text, rng, log);
      break;
    case 3: {
      const std::size_t j = pick(rng, lines.size());
      log += "  line " + std::to_string(j + 1) + " deleted: " + lines[j] + "\n";
      lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(j));
      break;
    }
    case 4: {
      const std::size_t j = pick(rng, lines.size());
      log += "  line " + std::to_string(j + 1) + " duplicated: " + lines[j] + "\n";
      lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(j), lines[j]);
      break;
    }
    default: {  // a header turned into its array-of-tables twin (or back), else a key misspelt
      std::vector<std::size_t> headers;
      for (std::size_t j = 0; j < lines.size(); ++j)
        if (!lines[j].empty() && lines[j][0] == '[') headers.push_back(j);
      if (!headers.empty() && pick(rng, 2) == 0) {
        std::string& h = lines[headers[pick(rng, headers.size())]];
        h = h.rfind("[[", 0) == 0 ? h.substr(1, h.size() - 2) : "[" + h + "]";
        log += "  header changed to: " + h + "\n";
      } else {
        const std::size_t at = pick(rng, std::max<std::size_t>(1, line.find('=')));
        line[at] = static_cast<char>('a' + pick(rng, 26));
        log += "  key misspelt: " + line + "\n";
      }
    }
  }
  return join(lines);
}

}  // namespace

std::size_t pick(Rng& rng, std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); }

std::string mutate_toml(const std::string& text, Rng& rng, std::string& log) {
  std::string out = text;
  const std::size_t count = 1 + pick(rng, 3);
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t kind = pick(rng, 10);
    if (kind == 0) out = truncate(out, rng, log);
    else if (kind == 1) out = flip_bits(out, rng, log);
    else out = mutate_lines(out, rng, log);
  }
  return out;
}

std::string mutate_bytes(const std::string& bytes, Rng& rng, std::string& log) {
  return pick(rng, 3) == 0 ? truncate(bytes, rng, log) : flip_bits(bytes, rng, log);
}

}  // namespace talus::fuzz
