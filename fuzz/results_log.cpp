// libFuzzer target: the results-log parser (store results_log::parse) and the conversion of
// its rows to Samples, on arbitrary bytes. A damaged header is kCorruption, a torn tail is cut;
// the good prefix must be consistent with what parse reports.
#include <cstddef>
#include <cstdint>
#include <string>

#include "results_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace rl = lfdem::store::results_log;
  auto r = rl::parse(std::string(reinterpret_cast<const char*>(data), size));
  if (!r.ok()) return 0;
  if (r->values.size() != r->rows * r->columns.size() || r->good_bytes > r->file_bytes ||
      r->header_bytes > r->good_bytes || r->file_bytes != size)
    __builtin_trap();
  (void)rl::to_samples(*r, r->rows / 2);
  return 0;
}
