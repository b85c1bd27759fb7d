// snapshots.log encoding (see snapshot_log.hpp).
#include "snapshot_log.hpp"

#include <cstring>

#include "lfdem/store/checksum.hpp"

namespace lfdem::store::snapshot_log {
namespace {

constexpr char kMagic[8] = {'L', 'F', 'D', 'E', 'M', 'S', 'N', '1'};
constexpr const char* kScalars[] = {"strain", "time", "shear_rate", "Lx", "Ly", "Lz", "shift"};

template <typename T>
void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <typename T>
void put_all(std::string& out, const std::vector<T>& v) {
  out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

template <typename T>
bool get(const std::string& in, std::size_t& pos, std::size_t end, T& v) {
  if (pos > end || end - pos < sizeof v) return false;
  std::memcpy(&v, in.data() + pos, sizeof v);
  pos += sizeof v;
  return true;
}

template <typename T>
bool get_all(const std::string& in, std::size_t& pos, std::size_t end, std::uint64_t n, std::vector<T>& v) {
  if (pos > end || n > (end - pos) / sizeof(T)) return false;
  v.resize(n);
  std::memcpy(v.data(), in.data() + pos, n * sizeof(T));
  pos += n * sizeof(T);
  return true;
}

std::string field_names() {
  std::string names;
  auto add = [&](const char* n) { names += (names.empty() ? "" : ",") + std::string(n); };
  for (const char* s : kScalars) add(s);
  for (const auto& f : frame_particle_fields()) add(f.name);
  for (const auto& f : frame_particle_int_fields()) add(f.name);
  for (const auto& f : frame_pair_fields()) add(f.name);
  for (const auto& f : frame_pair_int_fields()) add(f.name);
  return names;
}

}  // namespace

std::string encode_header() {
  const std::string names = field_names();
  std::string out(kMagic, sizeof kMagic);
  put(out, static_cast<std::uint32_t>(names.size()));
  out += names;
  put(out, fnv1a64(out));
  return out;
}

std::string encode_record(const Frame& f) {
  std::string payload;
  for (double v : {f.strain, f.time, f.shear_rate, f.Lx, f.Ly, f.Lz, f.shift}) put(payload, v);
  put(payload, static_cast<std::uint64_t>(f.particles()));
  put(payload, static_cast<std::uint64_t>(f.pairs()));
  for (const auto& fd : frame_particle_fields()) put_all(payload, f.*fd.member);
  for (const auto& fd : frame_particle_int_fields()) put_all(payload, f.*fd.member);
  for (const auto& fd : frame_pair_fields()) put_all(payload, f.*fd.member);
  for (const auto& fd : frame_pair_int_fields()) put_all(payload, f.*fd.member);
  std::string out;
  out.reserve(payload.size() + 16);
  put(out, static_cast<std::uint64_t>(payload.size()));
  out += payload;
  put(out, fnv1a64(payload));
  return out;
}

std::uint64_t header_bytes_for(std::uint32_t names_len) {
  return sizeof kMagic + sizeof(std::uint32_t) + names_len + sizeof(std::uint64_t);
}

Result<std::uint32_t> header_names_length(const std::string& bytes) {
  std::size_t pos = sizeof kMagic;
  std::uint32_t names_len = 0;
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0 ||
      !get(bytes, pos, bytes.size(), names_len))
    return Status::corruption("snapshots.log: bad or truncated header");
  return names_len;
}

Result<std::uint64_t> parse_header(const std::string& bytes) {
  auto names_len = header_names_length(bytes);
  if (!names_len.ok()) return names_len.status();
  std::size_t pos = sizeof kMagic + sizeof(std::uint32_t);
  if (bytes.size() - pos < *names_len) return Status::corruption("snapshots.log: bad or truncated header");
  const std::string names = bytes.substr(pos, *names_len);
  pos += *names_len;
  const std::uint64_t expect = fnv1a64(std::string_view(bytes.data(), pos));
  std::uint64_t stored = 0;
  if (!get(bytes, pos, bytes.size(), stored) || stored != expect)
    return Status::corruption("snapshots.log: header checksum mismatch");
  if (names != field_names())
    return Status::conflict("snapshots.log: written with other frame fields than this build's");
  return static_cast<std::uint64_t>(pos);
}

bool record_checksum_ok(const std::string& record) {
  if (record.size() < 16) return false;
  std::uint64_t len = 0, sum = 0;
  std::memcpy(&len, record.data(), sizeof len);
  if (len != record.size() - 16) return false;
  std::memcpy(&sum, record.data() + 8 + len, sizeof sum);
  return sum == fnv1a64(std::string_view(record.data() + 8, len));
}

Result<Contents> parse(const std::string& bytes) {
  Contents c;
  c.file_bytes = bytes.size();
  auto header = parse_header(bytes);
  if (!header.ok()) return header.status();
  std::size_t pos = *header;
  c.header_bytes = c.good_bytes = pos;
  while (true) {
    std::size_t p = pos;
    std::uint64_t len = 0;
    if (!get(bytes, p, bytes.size(), len) || len > bytes.size() - p || bytes.size() - p - len < 8) break;
    const std::string_view payload(bytes.data() + p, len);
    std::uint64_t sum = 0;
    std::memcpy(&sum, bytes.data() + p + len, sizeof sum);
    if (sum != fnv1a64(payload) || len < sizeof(double)) break;
    Record r;
    std::memcpy(&r.strain, payload.data(), sizeof r.strain);
    r.offset = pos;
    r.bytes = 8 + len + 8;
    c.records.push_back(r);
    pos += r.bytes;
    c.good_bytes = pos;
  }
  return c;
}

Result<Frame> decode(const std::string& bytes, const Record& rec) {
  if (rec.offset > bytes.size() || rec.bytes > bytes.size() - rec.offset || rec.bytes < 16)
    return Status::corruption("snapshots.log: record outside the file");
  std::size_t pos = rec.offset + 8;
  const std::size_t end = rec.offset + rec.bytes - 8;
  Frame f;
  std::uint64_t n = 0, p = 0;
  bool ok = true;
  for (double* v : {&f.strain, &f.time, &f.shear_rate, &f.Lx, &f.Ly, &f.Lz, &f.shift}) ok = ok && get(bytes, pos, end, *v);
  ok = ok && get(bytes, pos, end, n) && get(bytes, pos, end, p);
  for (const auto& fd : frame_particle_fields()) ok = ok && get_all(bytes, pos, end, n * fd.width, f.*fd.member);
  for (const auto& fd : frame_particle_int_fields()) ok = ok && get_all(bytes, pos, end, n, f.*fd.member);
  for (const auto& fd : frame_pair_fields()) ok = ok && get_all(bytes, pos, end, p * fd.width, f.*fd.member);
  for (const auto& fd : frame_pair_int_fields()) ok = ok && get_all(bytes, pos, end, p, f.*fd.member);
  if (!ok || pos != end) return Status::corruption("snapshots.log: a record does not match the frame layout");
  return f;
}

}  // namespace lfdem::store::snapshot_log
