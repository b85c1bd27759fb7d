#include "results_log.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

#include "lfdem/store/checksum.hpp"

namespace lfdem::store::results_log {
namespace {

constexpr char kMagic[8] = {'L', 'F', 'D', 'E', 'M', 'R', 'L', '1'};

template <typename T>
void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <typename T>
bool get(const std::string& in, std::size_t& pos, T& v) {
  if (in.size() - pos < sizeof v || pos > in.size()) return false;
  std::memcpy(&v, in.data() + pos, sizeof v);
  pos += sizeof v;
  return true;
}

}  // namespace

std::string encode_header(const std::vector<std::string>& columns) {
  std::string names;
  for (std::size_t i = 0; i < columns.size(); ++i) names += (i ? "," : "") + columns[i];
  std::string out(kMagic, sizeof kMagic);
  put(out, static_cast<std::uint32_t>(columns.size()));
  put(out, static_cast<std::uint32_t>(names.size()));
  out += names;
  put(out, fnv1a64(out));
  return out;
}

std::string encode_records(const std::vector<double>& values, std::size_t ncols) {
  std::string out;
  out.reserve(values.size() * 8 + (ncols ? values.size() / ncols * 8 : 0));
  for (std::size_t r = 0; ncols && r < values.size() / ncols; ++r) {
    const std::string_view body(reinterpret_cast<const char*>(values.data() + r * ncols),
                                ncols * sizeof(double));
    out.append(body.data(), body.size());
    put(out, fnv1a64(body));
  }
  return out;
}

Result<Contents> parse(const std::string& bytes) {
  Contents c;
  c.file_bytes = bytes.size();
  std::size_t pos = sizeof kMagic;
  std::uint32_t ncols = 0, names_len = 0;
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0 ||
      !get(bytes, pos, ncols) || !get(bytes, pos, names_len) || bytes.size() - pos < names_len)
    return Status::corruption("results.log: bad or truncated header");
  const std::string names = bytes.substr(pos, names_len);
  pos += names_len;
  const std::uint64_t expect = fnv1a64(std::string_view(bytes.data(), pos));
  std::uint64_t stored = 0;
  if (!get(bytes, pos, stored) || stored != expect)
    return Status::corruption("results.log: header checksum mismatch");
  for (std::size_t start = 0; start <= names.size() && ncols > 0;) {
    std::size_t comma = names.find(',', start);
    if (comma == std::string::npos) comma = names.size();
    c.columns.push_back(names.substr(start, comma - start));
    start = comma + 1;
  }
  if (c.columns.size() != ncols) return Status::corruption("results.log: column count mismatch");
  c.header_bytes = c.good_bytes = pos;
  const std::size_t body = ncols * sizeof(double);
  while (bytes.size() - pos >= body + sizeof(std::uint64_t)) {
    const std::string_view rec(bytes.data() + pos, body);
    std::uint64_t sum = 0;
    std::memcpy(&sum, bytes.data() + pos + body, sizeof sum);
    if (sum != fnv1a64(rec)) break;
    const std::size_t old = c.values.size();
    c.values.resize(old + ncols);
    std::memcpy(c.values.data() + old, rec.data(), body);
    pos += body + sizeof sum;
    ++c.rows;
    c.good_bytes = pos;
  }
  return c;
}

std::vector<std::string> current_columns() {
  std::vector<std::string> out;
  for (const SampleColumn& col : sample_columns()) out.emplace_back(col.name);
  return out;
}

std::vector<Sample> to_samples(const Contents& c, std::size_t first_row) {
  std::vector<double Sample::*> member(c.columns.size(), nullptr);
  for (std::size_t i = 0; i < c.columns.size(); ++i)
    for (const SampleColumn& col : sample_columns())
      if (c.columns[i] == col.name) member[i] = col.member;
  const std::size_t n = c.columns.size();
  Sample blank;  // the members this log lacks: NaN, since an older build never measured them
  for (const SampleColumn& col : sample_columns()) {
    bool present = false;
    for (const std::string& name : c.columns) present = present || name == col.name;
    if (!present) blank.*col.member = std::numeric_limits<double>::quiet_NaN();
  }
  std::vector<Sample> out;
  for (std::size_t r = first_row; r < c.rows; ++r) {
    Sample s = blank;
    for (std::size_t i = 0; i < n; ++i)
      if (member[i]) s.*member[i] = c.values[r * n + i];
    out.push_back(s);
  }
  return out;
}

std::vector<double> from_samples(const std::vector<Sample>& samples) {
  const auto& cols = sample_columns();
  std::vector<double> out;
  out.reserve(samples.size() * cols.size());
  for (const Sample& s : samples)
    for (const SampleColumn& col : cols) out.push_back(s.*col.member);
  return out;
}

Result<Upgraded> upgrade(const Contents& c, const std::vector<std::string>& columns) {
  std::vector<std::size_t> from(columns.size(), c.columns.size());  // c.columns.size(): absent
  Upgraded u;
  for (std::size_t k = 0; k < columns.size(); ++k) {
    for (std::size_t i = 0; i < c.columns.size(); ++i)
      if (c.columns[i] == columns[k]) from[k] = i;
    if (from[k] == c.columns.size()) u.added += (u.added.empty() ? "" : ", ") + columns[k];
  }
  std::string dropped;
  for (const std::string& name : c.columns)
    if (std::find(columns.begin(), columns.end(), name) == columns.end())
      dropped += (dropped.empty() ? "" : ", ") + name;
  if (!dropped.empty())
    return Status::conflict("written with columns this build lacks (" + dropped + ")");
  const std::size_t n = c.columns.size();
  std::vector<double> values;
  values.reserve(c.rows * columns.size());
  for (std::size_t r = 0; r < c.rows; ++r)
    for (std::size_t k = 0; k < columns.size(); ++k)
      values.push_back(from[k] < n ? c.values[r * n + from[k]] : std::numeric_limits<double>::quiet_NaN());
  u.bytes = encode_header(columns) + encode_records(values, columns.size());
  return u;
}

}  // namespace lfdem::store::results_log
