// lfdemctl's command line (CLI11, one table of commands): help of every command, a bad value
// or a missing argument names the option or argument, and the usage text lists every command.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "args.hpp"

namespace {

using Args = std::vector<std::string>;

std::string error_of(const Args& a) { return lfdemctl::parse_args(a, "", "").error; }

TEST(LfdemctlArgs, HelpOfTheWholeAndOfEachCommand) {
  const auto top = lfdemctl::parse_args({"--help"}, "", "");
  ASSERT_TRUE(top.help);
  EXPECT_EQ(top.help_text, lfdemctl::usage_text());
  struct Case {
    Args args;
    std::vector<std::string> says;
  };
  const Case cases[] = {
      {{"submit", "--help"}, {"Usage: lfdemctl submit", "SPEC.json", "--name", "--priority",
                              "--idempotency-key", "--wait"}},
      {{"list", "-h"}, {"Usage: lfdemctl list", "--state", "--limit"}},
      {{"timeseries", "--help"}, {"--csv", "--columns", "--from-strain"}},
      {{"extend", "--help"}, {"--strain", "REQUIRED"}},
      {{"sweep", "add", "--help"}, {"Usage: lfdemctl sweep add", "ID", "FILE"}},
      {{"sweep", "submit", "--help"}, {"--name", "--idempotency-key"}},
  };
  for (const Case& c : cases) {
    const auto r = lfdemctl::parse_args(c.args, "", "");
    ASSERT_TRUE(r.help) << c.args[0];
    EXPECT_TRUE(r.error.empty()) << r.error;
    for (const std::string& s : c.says)
      EXPECT_NE(r.help_text.find(s), std::string::npos) << c.args[0] << " lacks " << s << ":\n"
                                                        << r.help_text;
  }
  for (const char* line : {"  submit SPEC.json [--name N] [--priority P]", "  extend ID --strain S",
                           "  download ID NAME [-o FILE]", "  sweep add ID FILE",
                           "  sweep table ID [--csv FILE|-]", "  sweep retry ID"})
    EXPECT_NE(lfdemctl::usage_text().find(line), std::string::npos) << line;
}

TEST(LfdemctlArgs, BadValuesNameTheOption) {
  struct Case {
    Args args;
    std::string says;
  };
  const Case cases[] = {
      {{"submit", "s.json", "--priority", "high"}, "--priority: 'high' is not an integer"},
      {{"list", "--limit", "0"}, "--limit: '0' is not a positive integer"},
      {{"list", "--limit", "ten"}, "--limit"},
      {{"extend", "j-1", "--strain", "far"}, "--strain: 'far' is not a finite number"},
      {{"extend", "j-1"}, "--strain is required"},
      {{"timeseries", "j-1", "--from-strain", "nan"}, "--from-strain"},
      {{"--server", "127.0.0.1:1", "list"}, "--server: must be a URL"},
      {{"status"}, "ID is required"},
      {{"sweep", "add", "s-1"}, "FILE is required"},
      {{"status", "j-1", "j-2"}, "j-2"},
      {{"list", "--wait"}, "--wait"},
      {{"frobnicate"}, "unknown command frobnicate"},
      {{"sweep", "frob"}, "unknown command sweep frob"},
      {{"sweep"}, "sweep needs a sub-command"},
      {{}, "no command given"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.args);
    EXPECT_NE(e.find(c.says), std::string::npos) << (c.args.empty() ? "" : c.args[0]) << " -> '"
                                                 << e << "'";
  }
  // The environment's server gets the same check as the flag.
  EXPECT_NE(lfdemctl::parse_args({"list"}, "localhost:80", "").error.find("--server"),
            std::string::npos);
}

TEST(LfdemctlArgs, OptionsReachTheirCommand) {
  const auto a = lfdemctl::parse_args(
      {"timeseries", "j-7", "--csv", "-", "--from-strain", "0.5", "--json"}, "", "");
  ASSERT_TRUE(a.error.empty()) << a.error;
  EXPECT_EQ(a.inv.command, "timeseries");
  EXPECT_EQ(a.inv.positional, Args{"j-7"});
  EXPECT_EQ(a.inv.get("--csv"), "-");
  EXPECT_EQ(a.inv.get("--from-strain"), "0.5");
  EXPECT_FALSE(a.inv.has("--columns"));
  EXPECT_TRUE(a.inv.json);
  const auto s = lfdemctl::parse_args({"sweep", "add", "s-1", "pts.json"}, "", "/t");
  ASSERT_TRUE(s.error.empty()) << s.error;
  EXPECT_EQ(s.inv.command, "sweep add");
  EXPECT_EQ(s.inv.positional, (Args{"s-1", "pts.json"}));
  EXPECT_EQ(s.inv.token_file, "/t");
  const auto w = lfdemctl::parse_args({"watch", "j-1", "--poll"}, "", "");
  EXPECT_TRUE(w.inv.flags.count("--poll"));
}

// The study commands: two-valued flags arrive as "LO HI", each value checked, and a missing
// or short one names its flag.
TEST(LfdemctlArgs, StudyFlagsTakeTwoValuesAndNameTheFlag) {
  const Args ok = {"study", "jamming", "--base", "b.json", "--phi-range", "0.45", "0.6",
                   "--frictionless", "0.1", "0.3", "--frictional", "70", "562",
                   "--target-error", "0.005", "--budget-core-hours", "2"};
  const auto a = lfdemctl::parse_args(ok, "", "");
  ASSERT_TRUE(a.error.empty()) << a.error;
  EXPECT_EQ(a.inv.command, "study jamming");
  EXPECT_EQ(a.inv.get("--phi-range"), "0.45 0.6");
  EXPECT_EQ(a.inv.get("--frictional"), "70 562");
  EXPECT_EQ(a.inv.get("--budget-core-hours"), "2");
  struct Case {
    Args args;
    std::string says;
  };
  auto without = [&](const std::string& flag, int values) {
    Args out;
    for (std::size_t i = 0; i < ok.size(); ++i) {
      if (ok[i] == flag) { i += values; continue; }
      out.push_back(ok[i]);
    }
    return out;
  };
  Args short_range = ok;
  short_range.erase(short_range.begin() + 6);  // --phi-range 0.45 --frictionless ...
  Args bad_number = ok;
  bad_number[6] = "high";
  const Case cases[] = {
      {without("--phi-range", 2), "--phi-range is required"},
      {without("--base", 1), "--base is required"},
      {without("--budget-core-hours", 1), "--budget-core-hours is required"},
      {short_range, "--phi-range"},
      {bad_number, "--phi-range: 'high' is not a finite number"},
      {{"study"}, "study needs a sub-command (jamming, list, show, cancel)"},
      {{"study", "frob"}, "unknown command study frob"},
      {{"study", "show"}, "ID is required"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.args);
    EXPECT_NE(e.find(c.says), std::string::npos) << c.says << " -> '" << e << "'";
  }
  EXPECT_NE(lfdemctl::usage_text().find("  study jamming --base SPEC.json --phi-range LO HI"),
            std::string::npos);
  EXPECT_NE(lfdemctl::usage_text().find("  study show ID"), std::string::npos);
}

}  // namespace
