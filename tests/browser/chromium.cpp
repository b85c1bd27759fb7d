// Headless Chromium runs for the dashboard tests (see chromium.hpp).
#include "chromium.hpp"

#include <regex>
#include <sstream>

#include "harness.hpp"

namespace lfdem::testing {

namespace {

// The flags that work on this machine as root in a container: no sandbox, no GPU, and nothing
// that talks to the network on its own (the page must not need it either).
std::vector<std::string> base_args(const std::string& profile, int budget_ms) {
  return {"/usr/bin/timeout", "120", chromium_path(), "--headless", "--no-sandbox",
          "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
          "--disable-component-update", "--disable-sync", "--disable-extensions",
          "--hide-scrollbars", "--user-data-dir=" + profile, "--enable-logging=stderr", "--v=0",
          "--virtual-time-budget=" + std::to_string(budget_ms)};
}

}  // namespace

std::string chromium_path() { return LFDEM_CHROMIUM_PATH; }

std::optional<std::string> PageDump::attribute(const std::string& id,
                                               const std::string& attr) const {
  std::size_t at = std::string::npos;
  if (id == "body") {
    at = dom.find("<body");
  } else {
    const std::string key = "id=\"" + id + "\"";
    at = dom.find(key);
    if (at != std::string::npos) at = dom.rfind('<', at);
  }
  if (at == std::string::npos) return std::nullopt;
  const std::size_t end = dom.find('>', at);
  const std::string tag = dom.substr(at, end == std::string::npos ? std::string::npos : end - at);
  const std::regex re("\\s" + attr + "=\"([^\"]*)\"");
  std::smatch m;
  if (!std::regex_search(tag, m, re)) return std::nullopt;
  return m[1].str();
}

long PageDump::number(const std::string& id, const std::string& attr) const {
  auto v = attribute(id, attr);
  if (!v || v->empty()) return -1;
  try {
    std::size_t used = 0;
    const long n = std::stol(*v, &used);
    return used == v->size() ? n : -1;
  } catch (...) {
    return -1;
  }
}

std::size_t PageDump::count(const std::string& needle) const {
  std::size_t n = 0;
  for (std::size_t at = dom.find(needle); at != std::string::npos; at = dom.find(needle, at + 1))
    ++n;
  return n;
}

PageDump load_page(const std::string& url, int budget_ms) {
  TempDir profile;
  auto args = base_args(profile.path(), budget_ms);
  args.push_back("--dump-dom");
  args.push_back(url);
  PageDump page;
  page.exit_status = run_capture(args, page.dom, page.log);
  std::istringstream lines(page.log);
  for (std::string line; std::getline(lines, line);)
    if (line.find(":CONSOLE") != std::string::npos) page.console.push_back(line);
  return page;
}

}  // namespace lfdem::testing
