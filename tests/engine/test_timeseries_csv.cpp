// sample_columns() covers every Sample member once, in order, and the CSV round-trips exactly.
#include <gtest/gtest.h>

#include <cstdlib>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "lfdem/sample.hpp"
#include "lfdem/timeseries_csv.hpp"

namespace lfdem {
namespace {

TEST(SampleColumns, EveryMemberOnceInDeclarationOrder) {
  const auto& cols = sample_columns();
  // Sample holds only doubles, so its size counts its members.
  ASSERT_EQ(cols.size(), sizeof(Sample) / sizeof(double));
  EXPECT_STREQ(cols.front().name, "strain");
  Sample s;
  std::set<std::string> names;
  const char* previous = nullptr;
  for (const SampleColumn& c : cols) {
    EXPECT_TRUE(names.insert(c.name).second) << "duplicate column " << c.name;
    EXPECT_NE(std::string(c.unit), "") << c.name;
    const char* address = reinterpret_cast<const char*>(&(s.*(c.member)));
    if (previous) EXPECT_GT(address, previous) << c.name << " out of declaration order";
    previous = address;
  }
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
  return out;
}

TEST(TimeseriesCsv, HeaderThenFullPrecisionRows) {
  std::ostringstream out;
  TimeseriesCsvWriter w(out);
  EXPECT_EQ(out.str(), timeseries_csv_header() + "\n");  // header written at once
  Sample s;
  int k = 1;
  for (const SampleColumn& c : sample_columns()) s.*(c.member) = 1.0 / 3.0 * k++;
  s.min_gap = -1e-300;
  ASSERT_TRUE(w.write(s));
  std::istringstream in(out.str());
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  const auto names = split(header);
  const auto values = split(row);
  ASSERT_EQ(names.size(), sample_columns().size());
  ASSERT_EQ(values.size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(names[i], sample_columns()[i].name);
    EXPECT_EQ(std::strtod(values[i].c_str(), nullptr), s.*(sample_columns()[i].member)) << names[i];
  }
}

}  // namespace
}  // namespace lfdem
