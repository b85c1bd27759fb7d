// lfdemctl units: argument parsing, spec loading (relative configuration files) and formatting.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "args.hpp"
#include "commands.hpp"
#include "contract.hpp"
#include "format.hpp"
#include "harness.hpp"
#include "lfdem/configuration.hpp"
#include "structure_commands.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

TEST(LfdemctlArgs, ParsesGlobalOptionsCommandsAndErrors) {
  auto a = lfdemctl::parse_args({"--server", "http://127.0.0.1:9", "--json", "submit", "s.json",
                                 "--wait", "--name", "n", "--priority", "3"},
                                "", "");
  ASSERT_TRUE(a.error.empty()) << a.error;
  EXPECT_EQ(a.inv.server, "http://127.0.0.1:9");
  EXPECT_TRUE(a.inv.json);
  EXPECT_EQ(a.inv.command, "submit");
  EXPECT_EQ(a.inv.positional, std::vector<std::string>{"s.json"});
  EXPECT_TRUE(a.inv.flags.count("--wait"));
  EXPECT_EQ(a.inv.get("--priority"), "3");
  EXPECT_EQ(lfdemctl::parse_args({"list"}, "http://h:1", "").inv.server, "http://h:1");
  EXPECT_FALSE(lfdemctl::parse_args({"status"}, "", "").error.empty());
  EXPECT_FALSE(lfdemctl::parse_args({"extend", "j-1"}, "", "").error.empty());
  EXPECT_FALSE(lfdemctl::parse_args({"frobnicate"}, "", "").error.empty());
  EXPECT_FALSE(lfdemctl::parse_args({"list", "--wait"}, "", "").error.empty());
  EXPECT_FALSE(lfdemctl::parse_args({"--server", "127.0.0.1:1", "list"}, "", "").error.empty());
  EXPECT_TRUE(lfdemctl::parse_args({"download", "j-1", "results.h5", "-o", "x"}, "", "")
                  .error.empty());
}

TEST(LfdemctlSpec, ConfigurationFileIsSentInline) {
  // Issue 9: the daemon opens no client paths, so lfdemctl sends the file's content. (Before,
  // a relative configuration.file was made absolute and sent as a path.)
  TempDir dir;
  fs::create_directories(dir.file("specs"));
  fs::create_directories(dir.file("confs"));
  std::ofstream(dir.file("confs/c.dat")) << "# np1 np2 vf lx ly lz vf1 vf2 disp\nrelative\n";
  std::ofstream(dir.file("abs.dat")) << "absolute\n";
  std::ofstream(dir.file("specs/s.json"))
      << R"({"configuration":{"file":"../confs/c.dat"},"control":{"stress":1},"strain":0.1})";
  json spec;
  std::string error;
  ASSERT_TRUE(lfdemctl::load_spec_for_submit(dir.file("specs/s.json"), spec, error)) << error;
  EXPECT_FALSE(spec["configuration"].contains("file"));
  EXPECT_EQ(spec["configuration"]["inline"], "# np1 np2 vf lx ly lz vf1 vf2 disp\nrelative\n");
  std::ofstream(dir.file("abs.json"))
      << R"({"configuration":{"file":")" << dir.file("abs.dat") << R"("},"control":{"stress":1}})";
  ASSERT_TRUE(lfdemctl::load_spec_for_submit(dir.file("abs.json"), spec, error)) << error;
  EXPECT_EQ(spec["configuration"]["inline"], "absolute\n");
  EXPECT_FALSE(lfdemctl::load_spec_for_submit(dir.file("missing.json"), spec, error));
  // A configuration that is not there, or not a regular file, is an error naming it.
  std::ofstream(dir.file("gone.json"))
      << R"({"configuration":{"file":"gone.dat"},"control":{"stress":1}})";
  EXPECT_FALSE(lfdemctl::load_spec_for_submit(dir.file("gone.json"), spec, error));
  EXPECT_NE(error.find("gone.dat"), std::string::npos) << error;
  std::ofstream(dir.file("dev.json"))
      << R"({"configuration":{"file":"/dev/zero"},"control":{"stress":1}})";
  EXPECT_FALSE(lfdemctl::load_spec_for_submit(dir.file("dev.json"), spec, error));
  EXPECT_NE(error.find("not a regular file"), std::string::npos) << error;
}

TEST(LfdemctlFormat, ProgressLineAndDurations) {
  json job{{"state", "running"},
           {"progress", {{"strain", 0.5}, {"target_strain", 2.0}, {"fraction", 0.25},
                         {"eta_r", 12.5}, {"seconds_left", 75.0}}}};
  const std::string line = lfdemctl::progress_line(job, 20);
  EXPECT_EQ(line.substr(0, 22), "[#####...............]");
  EXPECT_NE(line.find("25.0%"), std::string::npos);
  EXPECT_NE(line.find("eta_r 12.5"), std::string::npos);
  EXPECT_NE(line.find("left 1m15s"), std::string::npos);
  EXPECT_EQ(lfdemctl::format_duration(3725), "1h02m");
  EXPECT_EQ(lfdemctl::format_duration(-1), "-");
}


// The result table prints each quantity's blocking fields as /result names them.
TEST(LfdemctlFormat, ResultTableShowsBlocksAndDrift) {
  const nlohmann::json r = nlohmann::json::parse(R"({
    "id": "j-000001", "state": "completed", "final": true, "discard_strain": 1,
    "method": "blocking", "window": {"samples": 96},
    "quantities": {
      "eta_r": {"mean": 25.5, "std_error": 0.4, "blocks": 12, "drift": false},
      "N2": {"mean": -6.1, "std_error": 0.7, "blocks": 9, "drift": true},
      "N1": {"mean": null, "std_error": null, "blocks": null, "drift": null}}})");
  const std::string text = lfdemctl::format_result(r);
  std::istringstream lines(text);
  std::string line, eta, n2;
  while (std::getline(lines, line)) {
    if (line.rfind("eta_r ", 0) == 0) eta = line;
    if (line.rfind("N2 ", 0) == 0) n2 = line;
  }
  EXPECT_NE(text.find("blocks"), std::string::npos) << text;
  EXPECT_NE(eta.find(" 12 "), std::string::npos) << eta;
  EXPECT_NE(eta.find("no"), std::string::npos) << eta;
  EXPECT_NE(n2.find(" 9 "), std::string::npos) << n2;
  EXPECT_NE(n2.find("yes"), std::string::npos) << n2;
  EXPECT_NE(text.find("N1 "), std::string::npos) << text;  // a window too short: nulls print
}

// Route templates from the generated contract, filled: {id}, then a second placeholder of any
// name ({name}, {k}), each percent-encoded.
// The structure table's columns start at the same place in the header and in every row, for
// numbers of every length the frames give (signs, exponents, a missing value).
TEST(LfdemctlFormat, StructureColumnsLineUpWithTheirHeader) {
  auto frame = [](int index, double strain, double psi_s, double spacing) {
    return nlohmann::json{{"index", index},
                           {"strain", strain},
                           {"psi", {{"small", psi_s}, {"large", -0.000123}}},
                           {"layer_spacing", {{"small", spacing}, {"large", nullptr}}},
                           {"contacts_per_particle", {{"ss", 1.5}, {"sl", 0.25}, {"ll", 0}}}};
  };
  const nlohmann::json doc{
      {"frames", {frame(0, 0, 0.5, 1.25), frame(12, 12.345, -1.23e-5, 0.000123), frame(7, 3, 0.987, 10.5)}},
      {"g_r", nlohmann::json::object()}};
  std::istringstream text(lfdemctl::format_structure(doc));
  std::string line, header;
  std::getline(text, line);  // N_small ... N_large ...
  std::getline(text, header);
  // The start of each column after the (right-aligned) index: the positions after a run of two
  // or more spaces.
  auto starts = [](const std::string& l) {
    std::vector<size_t> at;
    for (size_t k = 6; k < l.size(); ++k)
      if (l[k] != ' ' && l[k - 1] == ' ' && l[k - 2] == ' ') at.push_back(k);
    return at;
  };
  const std::vector<size_t> want = starts(header);
  ASSERT_EQ(want.size(), 6u) << header;
  for (int row = 0; row < 3; ++row) {
    ASSERT_TRUE(std::getline(text, line));
    EXPECT_EQ(starts(line), want) << header << "\n" << line;
  }
}

TEST(LfdemctlContract, RoutePathFillsIdAndTheSecondPlaceholder) {
  namespace route = lfdemctl::contract::route;
  EXPECT_EQ(lfdemctl::route_path(route::getJobSnapshot, "j-000002", "7"), "/v1/jobs/j-000002/snapshots/7");
  EXPECT_EQ(lfdemctl::route_path(route::getJobFile, "j-1", "ckpt 1.h5"), "/v1/jobs/j-1/files/ckpt%201.h5");
  EXPECT_EQ(lfdemctl::route_path(route::getJobStructure, "j-1"), "/v1/jobs/j-1/structure");
}

}  // namespace
}  // namespace lfdem::testing
