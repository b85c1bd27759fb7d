// The self-verifying header of a checkpoint file (internal to store/). Every checkpoint is an
// HDF5 file with a 512-byte user block (HDF5 skips it: h5py and h5dump open the file as any
// other); the store writes this header into the user block once the image is complete, and the
// reader checks it before HDF5 sees a single byte. Little-endian:
//
//   offset size  field
//        0    8  magic "LFDEMCKP"
//        8    4  header version (kHeaderVersion)
//       12    4  user block size in bytes (kUserBlockBytes)
//       16    8  image length: bytes in the whole file, header included
//       24    8  FNV-1a 64 of every byte after the user block, [kUserBlockBytes, length)
//       32  480  zero
//
// It guards against accidental damage (torn writes, flipped bits, a file cut short or grown),
// not against an adversary: FNV-1a is not a MAC. Free functions, no state: thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "lfdem/store/checkpoint.hpp"
#include "lfdem/store/status.hpp"

namespace lfdem::store::checkpoint_header {

inline constexpr std::size_t kUserBlockBytes = 512;  // H5Pset_userblock: a power of 2, >= 512
inline constexpr std::uint32_t kHeaderVersion = 1;
inline constexpr std::string_view kMagic = "LFDEMCKP";
// The first 8 bytes of an HDF5 file without a user block (a checkpoint from before the header).
inline constexpr std::string_view kHdf5Signature = "\x89HDF\r\n\x1a\n";

enum class ImageKind {
  kSealed,  // the header checks out: magic, version, size, length, padding and checksum
  kLegacy,  // no header, the HDF5 signature at byte 0: verifiable only by a recorded checksum
};

// Writes the header into the first kUserBlockBytes of `image`: those bytes reserved, then the
// complete HDF5 image of a file created with a user block of that size (H5Fget_file_image
// copies from the superblock on). kInternal if nothing follows the reserved bytes.
Status seal(std::string& image);

// kSealed or kLegacy, else kCorruption naming the first check that failed ("checkpoint
// header: ..."). Reads only the header and hashes the rest: no HDF5 call.
Result<ImageKind> check(std::string_view image);

}  // namespace lfdem::store::checkpoint_header

namespace lfdem::store {

// The HDF5 part of the checkpoint reader alone, with no header or checksum check: the bytes go
// straight to HDF5. Only for the fuzz target fuzz/checkpoint_hdf5, which probes libhdf5 itself;
// production code reads through parse_checkpoint / read_checkpoint.
Result<CheckpointData> parse_checkpoint_hdf5_unverified(std::string bytes,
                                                        const std::string& name);

}  // namespace lfdem::store
