// The append-only binary log behind results.h5 (internal to store/).
//
//   header  "LFDEMRL1" | u32 ncols | u32 names_len | names (comma-joined) | u64 fnv1a64(all before)
//   record  ncols x f64 | u64 fnv1a64(the ncols x 8 bytes)           -- host (little) endian
//
// The header is written once, atomically, when the log is created. Records are appended and
// fsynced per batch. A crash can leave a torn last record; parsing stops at the first record
// that is short or fails its checksum and reports where the good prefix ends.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lfdem/sample.hpp"
#include "lfdem/store/status.hpp"

namespace lfdem::store::results_log {

std::string encode_header(const std::vector<std::string>& columns);
// `values` is row-major, columns.size() per row.
std::string encode_records(const std::vector<double>& values, std::size_t ncols);

struct Contents {
  std::vector<std::string> columns;
  std::vector<double> values;        // row-major, good records only
  std::size_t rows = 0;
  std::uint64_t header_bytes = 0;
  std::uint64_t good_bytes = 0;      // header + whole, checksum-valid records
  std::uint64_t file_bytes = 0;      // > good_bytes when the tail is torn or corrupt
};

// kCorruption when the header is damaged (the records cannot be interpreted without it).
Result<Contents> parse(const std::string& bytes);

// The current sample_columns() names.
std::vector<std::string> current_columns();

// A log written by an older build, whose columns are a subset of `columns`, as the bytes of the
// same log in `columns` (the columns it lacks NaN in every row; a torn tail left out) and the
// names of the columns added. kConflict, naming them, when the log has a column not in `columns`.
struct Upgraded {
  std::string bytes;
  std::string added;  // "a, b"
};
Result<Upgraded> upgrade(const Contents& c, const std::vector<std::string>& columns);

// Builds Samples from rows whose columns are `columns`, matched by name: a column the log has
// but Sample lacks is ignored, a Sample member the log lacks is NaN (not measured then).
std::vector<Sample> to_samples(const Contents& c, std::size_t first_row = 0);
// Row-major values of `samples` in sample_columns() order.
std::vector<double> from_samples(const std::vector<Sample>& samples);

}  // namespace lfdem::store::results_log
