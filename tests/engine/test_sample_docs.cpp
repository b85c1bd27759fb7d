// Every time-series column is described, the README's column table is the generated one, the
// "unknown column" answer names the closest column, and numbers print as people read them.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "lfdem/number_text.hpp"
#include "lfdem/sample.hpp"
#include "lfdem/sample_docs.hpp"

namespace lfdem {
namespace {

TEST(SampleDocs, EveryColumnIsDescribed) {
  for (const SampleColumn& c : sample_columns())
    EXPECT_FALSE(column_description(c.name).empty())
        << "column " << c.name << " has no description in engine/src/sample_docs.cpp";
  EXPECT_EQ(column_description("no_such_column"), "");
}

// On a difference the message holds the table to paste between the markers.
TEST(SampleDocs, TheReadmeColumnTableIsTheGeneratedOne) {
  std::ifstream in(std::string(LFDEM_SOURCE_DIR) + "/README.md");
  ASSERT_TRUE(in) << "README.md";
  std::stringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  const std::string begin =
      "<!-- timeseries-columns:begin (generated from sample_columns() and "
      "engine/src/sample_docs.cpp; tests/engine/test_sample_docs.cpp) -->\n";
  const std::string end = "<!-- timeseries-columns:end -->";
  const auto a = text.find(begin);
  const auto b = text.find(end);
  ASSERT_NE(a, std::string::npos) << "README.md lacks " << begin;
  ASSERT_NE(b, std::string::npos) << "README.md lacks " << end;
  EXPECT_EQ(text.substr(a + begin.size(), b - a - begin.size()), sample_columns_markdown())
      << "README.md's column table should read:\n"
      << sample_columns_markdown();
}

TEST(SampleDocs, AnUnknownColumnListsTheColumnsAndTheClosest) {
  const std::string why = unknown_column_reason("etar");
  EXPECT_EQ(why.rfind("unknown column etar (closest: eta_r); the columns are strain, time, ", 0), 0u)
      << why;
  EXPECT_NE(why.find("msd_z_large"), std::string::npos) << why;
  EXPECT_NE(unknown_column_reason("n1").find("(closest: N1)"), std::string::npos);
}

TEST(NumberText, ShortestTextReadsBackToTheSameDouble) {
  EXPECT_EQ(shortest_text(0.52), "0.52");  // not 0.52000000000000002
  EXPECT_EQ(shortest_text(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(shortest_text(0), "0");
  EXPECT_EQ(shortest_text(1e-300), "1e-300");
  for (double v : {1.0 / 3, 2.0 / 3e7, -1e-300, 6.02214076e23, 496.7, 110.0})
    EXPECT_EQ(std::strtod(shortest_text(v).c_str(), nullptr), v) << shortest_text(v);
}

// lfdem run's summary printed "N1 4.346 +- 6.1" beside "eta_r 38.9 +- 5.2".
TEST(NumberText, AMeanIsWrittenToItsErrorsPrecision) {
  EXPECT_EQ(mean_text(4.34567, 6.1), "4.3");
  EXPECT_EQ(mean_text(38.912, 5.2), "38.9");
  EXPECT_EQ(mean_text(1.61137, 0.36), "1.61");
  EXPECT_EQ(mean_text(255.55593, 26.4), "256");
  EXPECT_EQ(mean_text(1268.69, 789.2), "1270");
  EXPECT_EQ(mean_text(-113.51199, 29.7), "-114");
  EXPECT_EQ(mean_text(0.0429212, 0.00485), "0.0429");
  EXPECT_EQ(mean_text(-0.001, 0.5), "0.00");
  EXPECT_EQ(mean_text(10, 2.7e-16), "10");  // no error worth the name: the mean's own digits
  EXPECT_EQ(mean_text(12.3456, 0), "12.35");
  EXPECT_EQ(mean_text(12.3456, std::nan("")), "12.35");
}

TEST(NumberText, SignificantDigitsInOneNotationPerMagnitude) {
  EXPECT_EQ(significant_text(110.0), "110");  // not 1.1e+02 beside 496.7
  EXPECT_EQ(significant_text(496.7), "496.7");
  EXPECT_EQ(significant_text(12.3456), "12.35");
  EXPECT_EQ(significant_text(0.0012346), "0.001235");
  EXPECT_EQ(significant_text(1.5e-6), "1.5e-06");
  EXPECT_EQ(significant_text(2.0), "2");
  EXPECT_EQ(significant_text(123456789.0), "1.235e+08");
  EXPECT_EQ(significant_text(0.0), "0");
}

}  // namespace
}  // namespace lfdem
