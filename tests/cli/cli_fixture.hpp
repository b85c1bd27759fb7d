// What every test of the real lfdem binary needs, written once: a fresh directory per test,
// the binary run in it with stdout and stderr captured apart, and a file written into it.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace lfdem::testing {

struct Outcome {
  int status = -1;  // the exit status, or -1 when the process did not exit by itself
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// `binary args` run by the shell in `dir`, its output captured in files beside the test's own.
inline Outcome run_in(const std::filesystem::path& dir, const std::string& binary,
                      const std::string& args) {
  const std::filesystem::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = "cd '" + dir.string() + "' && '" + binary + "' " + args + " >'" +
                          out.string() + "' 2>'" + err.string() + "'";
  const int raw = std::system(cmd.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
}

// A test of the lfdem binary: dir_ is empty at the start of each test and named after it.
class LfdemCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(::testing::TempDir()) /
           (std::string("lfdem_") + info->test_suite_name() + "_" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }

  Outcome lfdem(const std::string& args) { return run_in(dir_, LFDEM_BINARY, args); }

  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }

  std::filesystem::path dir_;
};

}  // namespace lfdem::testing
