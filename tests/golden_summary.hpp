// Golden summaries of regression scenes, shared by the test folders.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

// Golden summaries (style.md): a few rounded physical scalars of a regression scene,
// one per line as `name value abs_tol rel_tol  # comment`, kept beside the tests (tests/*/golden/).
// A value passes when |measured - golden| <= max(abs_tol, rel_tol |golden|). The
// measured values are printed in the same format so that a deliberate change of the
// physics can be reviewed and written back.
// `file` is relative to the source tree.
inline void compare_golden(const std::string& file, const std::map<std::string, double>& measured) {
  const std::string path = std::string(TALUS_SOURCE_DIR) + "/" + file;
  std::ifstream in(path);
  ASSERT_TRUE(in) << "cannot read " << path;
  std::printf("measured for %s:\n", file.c_str());
  for (const auto& [k, v] : measured) std::printf("  %s %.4g\n", k.c_str(), v);
  std::string line;
  std::size_t seen = 0;
  while (std::getline(in, line)) {
    line = line.substr(0, line.find('#'));
    std::istringstream row(line);
    std::string name;
    double value = 0, abs_tol = 0, rel_tol = 0;
    if (!(row >> name)) continue;
    ASSERT_TRUE(row >> value >> abs_tol >> rel_tol) << path << ": bad line '" << line << "'";
    const auto it = measured.find(name);
    ASSERT_NE(it, measured.end()) << path << " names '" << name << "', which the test does not measure";
    ++seen;
    EXPECT_NEAR(it->second, value, std::max(abs_tol, rel_tol * std::abs(value))) << file << ": " << name;
  }
  EXPECT_EQ(seen, measured.size()) << path << " misses some of the measured scalars";
}
