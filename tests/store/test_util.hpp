// Shared by the store tests: a fresh temporary directory per test, removed afterwards.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace lfdem::store::testing {

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "lfdem-store-XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data()) ? tmpl : std::string();
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// ASSERT that a Result/Status is ok, printing its message otherwise.
#define LFDEM_ASSERT_OK(expr)                                             \
  do {                                                                    \
    const auto& lfdem_r_ = (expr);                                        \
    ASSERT_TRUE(lfdem_r_.ok()) << ::lfdem::store::testing::describe(lfdem_r_); \
  } while (0)

inline std::string describe(const Status& s) { return s.to_string(); }
template <typename T>
std::string describe(const Result<T>& r) {
  return r.status().to_string();
}

}  // namespace lfdem::store::testing
