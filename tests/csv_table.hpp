// A CSV file of numbers with a header line (stress.csv of talus rve and of an
// RVE-backed point), read into rows keyed by column name: the one reader of the tests.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace talus::test {

struct Csv {
  std::vector<std::string> columns;
  std::vector<std::map<std::string, double>> rows;
  std::string header;
};

// Every row must have a value for every column (a test failure otherwise).
inline Csv read_csv(const std::filesystem::path& file) {
  Csv csv;
  std::ifstream in(file);
  std::getline(in, csv.header);
  std::stringstream h(csv.header);
  for (std::string c; std::getline(h, c, ',');) csv.columns.push_back(c);
  for (std::string line; std::getline(in, line);) {
    std::stringstream l(line);
    std::map<std::string, double> row;
    std::size_t k = 0;
    for (std::string v; std::getline(l, v, ','); ++k) row[csv.columns.at(k)] = std::stod(v);
    EXPECT_EQ(k, csv.columns.size()) << line;
    csv.rows.push_back(row);
  }
  return csv;
}

}  // namespace talus::test
