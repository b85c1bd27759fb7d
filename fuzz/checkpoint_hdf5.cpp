// libFuzzer target: the HDF5 half of the checkpoint reader alone
// (store::parse_checkpoint_hdf5_unverified), with no header or checksum in front, to keep
// probing libhdf5 and our reading of what it returns. NOT in the CI smoke (fuzz/run.sh smoke):
// libhdf5 itself (H5C_protect) can be driven to allocate more than 2 GB by a corrupt image
// within a few hundred inputs, a finding in the library that production avoids by never
// handing HDF5 unverified bytes (fuzz/README.md).
#include <cstddef>
#include <cstdint>
#include <string>

#include "checkpoint_header.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto r = lfdem::store::parse_checkpoint_hdf5_unverified(
      std::string(reinterpret_cast<const char*>(data), size), "fuzz-checkpoint-hdf5");
  if (r.ok()) {
    const auto& s = r->state;
    if (s.positions.size() != 3 * s.radii.size() || s.pair_j.size() != s.pair_i.size())
      __builtin_trap();
  }
  return 0;
}
