// Headless Chromium (Debian's `chromium`) for the dashboard tests: loads a page of a real
// lfdemd, lets its scripts run for a budget of virtual time, and returns the DOM they left and
// every console line the browser printed. Each load uses a fresh profile directory. Not
// thread-safe; one load at a time.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace lfdem::testing {

struct PageDump {
  int exit_status = -1;
  std::string dom;                    // document.documentElement.outerHTML after the budget
  std::vector<std::string> console;   // the "CONSOLE" lines of chromium's log (any level)
  std::string log;                    // the whole of chromium's stderr, for messages

  // The value of attribute `attr` on the first element with id `id` (or on <body> when id
  // is "body"); nullopt when the element or the attribute is missing.
  std::optional<std::string> attribute(const std::string& id, const std::string& attr) const;
  // The same, as an integer; -1 when missing or not a number.
  long number(const std::string& id, const std::string& attr) const;
  // How often `needle` occurs in the DOM.
  std::size_t count(const std::string& needle) const;
};

// The chromium binary found by CMake.
std::string chromium_path();

// Loads url with --virtual-time-budget=budget_ms and --dump-dom.
PageDump load_page(const std::string& url, int budget_ms = 5000);

}  // namespace lfdem::testing
