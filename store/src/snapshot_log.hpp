// The append-only binary log behind snapshots.h5 (internal to store/), as results.log is for
// results.h5:
//
//   header  "LFDEMSN1" | u32 names_len | names | u64 fnv1a64(all before)
//           names: the frame's scalar and field names in file order, comma-joined, so a log
//           written by a build with other fields is recognised instead of misread
//   record  u64 payload_len | payload | u64 fnv1a64(payload)         -- host (little) endian
//   payload f64 strain, time, shear_rate, Lx, Ly, Lz, shift | u64 N | u64 P |
//           the particle fields (N x width f64 each), the particle int fields (N i32 each),
//           the pair fields (P x width f64), the pair int fields (P i32), in table order
//
// A crash can leave a torn last record; parsing stops at the first record that is short or
// fails its checksum and reports where the good prefix ends.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lfdem/frame.hpp"
#include "lfdem/store/status.hpp"

namespace lfdem::store::snapshot_log {

std::string encode_header();
std::string encode_record(const Frame& frame);

struct Record {
  double strain = 0;
  std::uint64_t offset = 0;  // of the record's length field
  std::uint64_t bytes = 0;   // whole record
};

struct Contents {
  std::vector<Record> records;     // good records only, in file order
  std::uint64_t header_bytes = 0;
  std::uint64_t good_bytes = 0;    // header + whole, checksum-valid records
  std::uint64_t file_bytes = 0;    // > good_bytes when the tail is torn or corrupt
};

// kCorruption when the header is damaged or names other fields than this build's.
Result<Contents> parse(const std::string& bytes);

// The header alone, for a reader of the frame index that does not read the whole log: the
// names' length from the first 12 bytes, then the header's length in bytes from its whole
// text (header_bytes_for(names_len) of them), checked as parse() checks it.
Result<std::uint32_t> header_names_length(const std::string& first_bytes);
std::uint64_t header_bytes_for(std::uint32_t names_len);
Result<std::uint64_t> parse_header(const std::string& header);
// Record framing: a record is u64 payload_len, the payload (its first f64 the strain), then
// u64 checksum. True when `record` (one whole record) holds its own checksum.
inline constexpr std::uint64_t kRecordOverhead = 16;
bool record_checksum_ok(const std::string& record);
// The frame of the record at `rec` (which parse() returned for these bytes).
Result<Frame> decode(const std::string& bytes, const Record& rec);

}  // namespace lfdem::store::snapshot_log
