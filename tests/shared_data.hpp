// The ../shared directory that a few tests read (the reference code's configuration and output),
// and what such a test does when it is absent. Header-only; no state.
//
// Where ../shared is absent (a clone on its own), these tests skip. When the environment
// variable CI is set they fail instead: CI always has ../shared beside the clone, so a missing
// directory there is a broken set-up, not a reason to pass. LFDEM_SHARED_DIR in the environment
// overrides the directory fixed at configure time (tests/shared_data_check.cmake uses it to
// prove the failure).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace lfdem::testing {

inline std::filesystem::path shared_dir() {
  if (const char* env = std::getenv("LFDEM_SHARED_DIR"); env != nullptr && *env != '\0')
    return env;
  return LFDEM_SHARED_DIR;
}

inline bool ci_is_set() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && *ci != '\0';
}

}  // namespace lfdem::testing

// Use at the top of a test body: returns from it (skipped, or failed under CI) unless `file`
// exists.
#define LFDEM_REQUIRE_SHARED_FILE(file)                                                    \
  do {                                                                                     \
    const std::filesystem::path lfdem_required_ = (file);                                  \
    if (!std::filesystem::exists(lfdem_required_)) {                                       \
      if (::lfdem::testing::ci_is_set())                                                   \
        FAIL() << "CI is set but " << lfdem_required_                                      \
               << " is missing (../shared must be beside the clone)";                      \
      GTEST_SKIP() << lfdem_required_ << " not found (../shared is absent; CI runs this)"; \
    }                                                                                      \
  } while (0)
