// libFuzzer target: the production checkpoint reader (store::parse_checkpoint, what
// read_checkpoint runs on a file's bytes) with no recorded checksum, as `lfdem worker` reads the
// files of its job directory. The header in the HDF5 user block (magic, version, length,
// FNV-1a of the HDF5 part) is checked first; HDF5 parses only images that pass it. The header
// compares its checksum in a form libFuzzer's comparison tracing cannot copy (see
// store/src/checkpoint_header.cpp), so mutations do not get past it: what this target proves is
// that no input reaches HDF5 unverified and that the check itself is sound on any bytes.
// fuzz/checkpoint_hdf5 probes HDF5 behind the header.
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
