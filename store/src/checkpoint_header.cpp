// The checkpoint header in the HDF5 user block: written by seal, checked by check
// (checkpoint_header.hpp has the layout).
#include "checkpoint_header.hpp"

#include <cstring>

#include "lfdem/store/checksum.hpp"

namespace lfdem::store::checkpoint_header {
namespace {

constexpr std::size_t kVersionAt = 8, kBlockAt = 12, kLengthAt = 16, kChecksumAt = 24,
                      kPaddingAt = 32;

void put_le(std::string& out, std::size_t at, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}

std::uint64_t get_le(std::string_view in, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[at + i])) << (8 * i);
  return v;
}

std::uint64_t body_checksum(std::string_view image) {
  return fnv1a64(image.substr(kUserBlockBytes));
}

Status bad(const std::string& why) { return Status::corruption("checkpoint header: " + why); }

}  // namespace

Status seal(std::string& image) {
  if (image.size() <= kUserBlockBytes)
    return Status::internal("checkpoint image of " + std::to_string(image.size()) +
                            " bytes has no room for its " + std::to_string(kUserBlockBytes) +
                            "-byte header");
  std::memset(image.data(), 0, kUserBlockBytes);
  std::memcpy(image.data(), kMagic.data(), kMagic.size());
  put_le(image, kVersionAt, kHeaderVersion, 4);
  put_le(image, kBlockAt, kUserBlockBytes, 4);
  put_le(image, kLengthAt, image.size(), 8);
  put_le(image, kChecksumAt, body_checksum(image), 8);
  return {};
}

Result<ImageKind> check(std::string_view image) {
  if (image.size() >= kHdf5Signature.size() &&
      image.substr(0, kHdf5Signature.size()) == kHdf5Signature)
    return ImageKind::kLegacy;
  if (image.size() < kUserBlockBytes)
    return bad(std::to_string(image.size()) + " bytes, shorter than the " +
               std::to_string(kUserBlockBytes) + "-byte header (truncated)");
  if (image.substr(0, kMagic.size()) != kMagic)
    return bad("missing: the file starts neither with \"LFDEMCKP\" nor with the HDF5 signature");
  const std::uint64_t version = get_le(image, kVersionAt, 4);
  if (version != kHeaderVersion)
    return bad("version " + std::to_string(version) + ", this build reads " +
               std::to_string(kHeaderVersion));
  const std::uint64_t block = get_le(image, kBlockAt, 4);
  if (block != kUserBlockBytes)
    return bad("user block of " + std::to_string(block) + " bytes, expected " +
               std::to_string(kUserBlockBytes));
  const std::uint64_t length = get_le(image, kLengthAt, 8);
  if (length != image.size())
    return bad("length says " + std::to_string(length) + " bytes, the file has " +
               std::to_string(image.size()) + " (truncated or grown)");
  for (std::size_t i = kPaddingAt; i < kUserBlockBytes; ++i)
    if (image[i] != 0) return bad("byte " + std::to_string(i) + " of the padding is not zero");

  // Why the checksums are never compared with each other: libFuzzer's comparison tracing
  // (-use_cmp, on by default, and this library is built with -fsanitize=fuzzer-no-link for the
  // fuzz targets) records both operands of every integer comparison and copies one over the
  // other in later inputs. `stored == computed` would hand it the checksum of its own
  // mutation, which it writes into the header within a few hundred inputs, and HDF5 would
  // then parse unverified bytes: what this header exists to prevent. So only their XOR is
  // tested, against the constant zero, which tells the fuzzer nothing it can copy. The empty
  // asm hides where the XOR came from: without it the compiler folds `(a ^ b) != 0` back into
  // `a != b`.
  const std::uint64_t stored = get_le(image, kChecksumAt, 8);
  const std::uint64_t computed = body_checksum(image);
  std::uint64_t diff = stored ^ computed;
  asm volatile("" : "+r"(diff));
  if (diff != 0)
    return bad("checksum of bytes " + std::to_string(kUserBlockBytes) + ".." +
               std::to_string(image.size()) + " is " + format_fnv1a64(computed) +
               ", the header says " + format_fnv1a64(stored) + " (damaged)");
  return ImageKind::kSealed;
}

}  // namespace lfdem::store::checkpoint_header
