// libFuzzer target: the checkpoint reader (store parse_checkpoint) on corrupt HDF5 images.
// It must return a Status for any bytes; a crash inside HDF5 or our reading is a defect.
// Seeds are real checkpoints; the fuzzer mutates them past the whole-file checksum, which
// read_checkpoint checks first when a checksum is recorded.
#include <cstddef>
#include <cstdint>
#include <string>

#include "lfdem/store/checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto r = lfdem::store::parse_checkpoint(std::string(reinterpret_cast<const char*>(data), size),
                                          "fuzz-checkpoint");
  if (r.ok()) {
    // A checkpoint that validates is one a run could resume from: its lengths must agree.
    const auto& s = r->state;
    if (s.positions.size() != 3 * s.radii.size() || s.pair_j.size() != s.pair_i.size())
      __builtin_trap();
  }
  return 0;
}
