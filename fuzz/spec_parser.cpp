// libFuzzer target: the run spec parser (engine/spec parse_run_spec_text) on arbitrary text.
// A parse either returns a spec or a Error naming a field; anything else (a crash, an
// escaping exception, a sanitizer report, a hang) is a defect.
#include <cstddef>
#include <cstdint>
#include <string>

#include "lfdem/run_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  lfdem::SpecParseOptions opts;
  opts.base_dir = "/nonexistent-lfdem-fuzz";  // relative configuration.file paths go nowhere
  opts.extra_top_level_keys = {"name", "priority"};
  auto r = lfdem::parse_run_spec_text(text, opts);
  // Every error says why (the field may be "" when the bad key is the empty key).
  if (!r.ok() && r.error().reason.empty()) __builtin_trap();
  return 0;
}
