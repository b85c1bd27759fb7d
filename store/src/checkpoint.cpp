// Checkpoint files: EngineState <-> HDF5, built and read in memory (HDF5 core driver) so that
// the bytes go through the Env and its atomic commit. The header in the HDF5 user block
// (checkpoint_header.*) is checked before HDF5 parses anything.
#include "lfdem/store/checkpoint.hpp"

#include <cstdio>
#include <functional>
#include <type_traits>
#include <sstream>
#include <thread>

#include "checkpoint_header.hpp"
#include "h5_util.hpp"
#include "lfdem/store/worker_files.hpp"

namespace lfdem::store {
namespace {

using h5::Handle;

// The content checksum: FNV-1a 64 over every field as (name, byte length, raw bytes), in a
// fixed order. Host byte order (little-endian on every platform we build for).
class ContentHash {
 public:
  void add(std::string_view name, const void* p, std::size_t n) {
    h_ = fnv1a64(name, h_);
    const std::uint64_t len = n;
    h_ = fnv1a64(std::string_view(reinterpret_cast<const char*>(&len), sizeof len), h_);
    h_ = fnv1a64(std::string_view(static_cast<const char*>(p), n), h_);
  }
  template <typename T>
  void add(std::string_view name, const std::vector<T>& v) { add(name, v.data(), v.size() * sizeof(T)); }
  void add(std::string_view name, const std::string& s) { add(name, s.data(), s.size()); }
  template <typename T>
  void add_scalar(std::string_view name, T v) { add(name, &v, sizeof v); }
  // One EngineState field: arrays and text as their bytes, numbers as theirs.
  template <typename T>
  void add_field(std::string_view name, const T& v) {
    if constexpr (std::is_arithmetic_v<T>) add_scalar(name, v);
    else add(name, v.data(), v.size() * sizeof(v[0]));
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = kFnvOffset;
};

std::string content_checksum(const CheckpointData& c) {
  const EngineState& s = c.state;
  ContentHash h;
  h.add_scalar("format_version", static_cast<std::int64_t>(c.format_version));
  h.add("code_version", c.code_version);
  h.add("spec", c.spec);
  h.add_scalar("strain", c.strain);
  h.add_scalar("state_version", static_cast<std::int64_t>(s.version));
  for_each_state_field(s, [&](const StateFieldInfo& f, const auto& v) { h.add_field(f.name, v); });
  return format_fnv1a64(h.value());
}

// In-memory HDF5 files need names distinct among those open at once in this process.
std::string memory_name(const std::string& path) {
  std::ostringstream os;
  os << path << "@thread-" << std::hash<std::thread::id>()(std::this_thread::get_id());
  return os.str();
}

Handle core_fapl() {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_fapl_core(fapl.get(), 1 << 20, /*backing_store=*/0);
  // Default (earliest) format: an image taken from an open file with v2 superblocks fails
  // its superblock checksum on reopen. Integrity comes from our own two checksums instead.
  return fapl;
}

Status check_len(const char* name, std::size_t got, std::size_t want, const char* what) {
  if (got == want) return {};
  return Status::corruption(std::string("dataset ") + name + " has " + std::to_string(got) +
                            " values, expected " + std::to_string(want) + " (" + what + ")");
}

std::vector<hsize_t> dims_of(const StateFieldInfo& f, std::size_t n, std::size_t p) {
  const hsize_t count = f.count == StateCount::kParticles ? n : f.count == StateCount::kPairs ? p : 1;
  if (f.count == StateCount::kFixed) return {static_cast<hsize_t>(f.per)};
  if (f.per == 1) return {count};
  return {count, static_cast<hsize_t>(f.per)};
}

// Writes one EngineState field: numbers as root attributes, text as a text item, arrays as
// datasets shaped by the table.
template <typename T>
Status write_field(hid_t f, const StateFieldInfo& info, const T& v, std::size_t n, std::size_t p) {
  if constexpr (std::is_arithmetic_v<T>) {
    return h5::write_attr(f, info.name, v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return h5::write_text(f, info.name, v);
  } else {
    using E = typename T::value_type;
    return h5::write_dataset(f, info.name, std::vector<E>(v.begin(), v.end()), dims_of(info, n, p));
  }
}

// Reads one EngineState field as write_field wrote it; kCorruption names what is missing.
template <typename T>
Status read_field(hid_t f, const StateFieldInfo& info, T& out) {
  if constexpr (std::is_same_v<T, double>) {
    auto r = h5::read_attr_double(f, info.name);
    if (!r.ok()) return r.status();
    out = *r;
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    auto r = h5::read_attr_uint64(f, info.name);
    if (!r.ok()) return r.status();
    out = *r;
  } else if constexpr (std::is_same_v<T, std::string>) {
    auto r = h5::read_text(f, info.name);
    if (!r.ok()) return r.status();
    out = std::move(*r);
  } else if constexpr (std::is_same_v<T, StateBox>) {
    auto r = h5::read_dataset_double(f, info.name);
    if (!r.ok()) return r.status();
    if (Status st = check_len(info.name, r->data.size(), out.size(), "fixed length"); !st.ok())
      return st;
    std::copy(r->data.begin(), r->data.end(), out.begin());
  } else if constexpr (std::is_same_v<typename T::value_type, std::int32_t>) {
    auto r = h5::read_dataset_int32(f, info.name);
    if (!r.ok()) return r.status();
    out = std::move(r->data);
  } else {
    static_assert(std::is_same_v<typename T::value_type, double>, "a field type to read");
    auto r = h5::read_dataset_double(f, info.name);
    if (!r.ok()) return r.status();
    out = std::move(r->data);
  }
  return {};
}

Result<std::string> build_image(const CheckpointData& c, const std::string& name) {
  const EngineState& s = c.state;
  const std::size_t n = s.radii.size(), p = s.pair_i.size();
  if (std::string e = state_length_error(s); !e.empty())
    return Status::invalid("EngineState: " + e + " (N=" + std::to_string(n) +
                           ", P=" + std::to_string(p) + ")");
  Handle fapl = core_fapl();
  // Room for the header, which seal() writes once the image is complete.
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE));
  if (H5Pset_userblock(fcpl.get(), checkpoint_header::kUserBlockBytes) < 0)
    return h5::error("reserve the checkpoint header");
  Handle file(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()));
  if (!file.valid()) return h5::error("create in-memory checkpoint");
  const hid_t f = file.get();
  for (Status st : {
           h5::write_attr(f, "format_version", static_cast<std::int64_t>(c.format_version)),
           h5::write_attr(f, "code_version", c.code_version),
           h5::write_text(f, "spec", c.spec),
           h5::write_attr(f, "strain", c.strain),
           h5::write_attr(f, "content_checksum", content_checksum(c)),
           h5::write_attr(f, "state_version", static_cast<std::int64_t>(s.version)),
       }) {
    if (!st.ok()) return st;
  }
  for (const auto& [name, value] : c.provenance) {
    if (name == "code_version") continue;  // written above, and inside the content checksum
    if (Status st = h5::write_attr(f, name.c_str(), value); !st.ok()) return st;
  }
  Status written;
  for_each_state_field(s, [&](const StateFieldInfo& info, const auto& v) {
    if (written.ok()) written = write_field(f, info, v, n, p);
  });
  if (!written.ok()) return written;
  if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) return h5::error("flush in-memory checkpoint");
  const ssize_t size = H5Fget_file_image(f, nullptr, 0);
  if (size <= 0) return h5::error("size of checkpoint image");
  // H5Fget_file_image leaves the user block out (it copies from the base address on): the
  // file is the header's 512 bytes, then the image.
  const std::size_t at = checkpoint_header::kUserBlockBytes;
  std::string image(at + static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(f, image.data() + at, image.size() - at) != size)
    return h5::error("copy checkpoint image");
  if (Status st = checkpoint_header::seal(image); !st.ok()) return st;
  return image;
}

}  // namespace

Result<CheckpointData> parse_checkpoint_hdf5_unverified(std::string image,
                                                        const std::string& label) {
  if (image.empty()) return Status::corruption("empty file");
  h5::QuietErrors quiet;
  const std::string name = memory_name(label);
  Handle fapl = core_fapl();
  if (H5Pset_file_image(fapl.get(), image.data(), image.size()) < 0)
    return h5::error("load checkpoint image", ErrorCode::kInternal);
  Handle file(H5Fopen(name.c_str(), H5F_ACC_RDONLY, fapl.get()));
  if (!file.valid()) return h5::error("open (truncated or not HDF5)", ErrorCode::kCorruption);
  const hid_t f = file.get();
  CheckpointData c;
  EngineState& s = c.state;
  auto version = h5::read_attr_int64(f, "format_version");
  if (!version.ok()) return version.status();
  if (*version != kCheckpointFormatVersion)
    return Status::corruption("format_version " + std::to_string(*version) + ", expected " +
                              std::to_string(kCheckpointFormatVersion));
  c.format_version = static_cast<int>(*version);

  // Reads one item into `out` or returns its error.
#define LFDEM_READ(out, expr)            \
  do {                                   \
    auto r_ = (expr);                    \
    if (!r_.ok()) return r_.status();    \
    out = std::move(*r_);                \
  } while (0)
  std::string checksum;
  std::int64_t state_version = 0;
  LFDEM_READ(c.code_version, h5::read_attr_string(f, "code_version"));
  LFDEM_READ(c.spec, h5::read_text(f, "spec"));
  LFDEM_READ(c.strain, h5::read_attr_double(f, "strain"));
  LFDEM_READ(checksum, h5::read_attr_string(f, "content_checksum"));
  LFDEM_READ(state_version, h5::read_attr_int64(f, "state_version"));
#undef LFDEM_READ
  for (const char* name : kProvenanceNames) {
    if (std::string(name) == "code_version" || H5Aexists(f, name) <= 0) continue;
    auto v = h5::read_attr_string(f, name);
    if (!v.ok()) return v.status();
    c.provenance.emplace_back(name, std::move(*v));
  }
  Status read;
  for_each_state_field(s, [&](const StateFieldInfo& info, auto& v) {
    if (read.ok()) read = read_field(f, info, v);
  });
  if (!read.ok()) return read;
  s.version = static_cast<int>(state_version);
  if (s.version != EngineState::kVersion)
    return Status::corruption("state_version " + std::to_string(s.version) +
                              ", this engine reads " + std::to_string(EngineState::kVersion));
  if (std::string e = state_length_error(s); !e.empty()) return Status::corruption("dataset " + e);

  if (c.strain != s.strain) return Status::corruption("strain attribute differs from the state's");
  const std::string actual = content_checksum(c);
  if (actual != checksum)
    return Status::corruption("content checksum mismatch: stored " + checksum + ", computed " +
                              actual);
  return c;
}

std::string checkpoint_file_name(double strain) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "ckpt-%010.4f.h5", strain);
  return buf;
}

Result<CheckpointWritten> write_checkpoint(Env& env, const std::string& dir,
                                           const EngineState& state, const std::string& spec,
                                           const std::string& code_version,
                                           const FileAttributes& provenance) {
  CheckpointData c{state, spec, code_version, state.strain, kCheckpointFormatVersion, provenance};
  CheckpointWritten out;
  out.file = checkpoint_file_name(state.strain);
  out.path = join_path(dir, out.file);
  out.strain = state.strain;
  std::string image;
  {
    h5::QuietErrors quiet;
    auto built = build_image(c, memory_name(out.path));
    if (!built.ok()) return built.status();
    image = std::move(*built);
  }
  if (Status s = env.create_dirs(dir); !s.ok()) return s;
  if (Status s = env.write_file_atomic(out.path, image); !s.ok()) return s;
  out.bytes = image.size();
  out.checksum = fnv1a64_hex(image);
  return out;
}

Result<CheckpointData> read_checkpoint(Env& env, const std::string& path,
                                       const std::optional<std::string>& expected_checksum) {
  auto bytes = env.read_file(path);
  if (!bytes.ok()) return bytes.status();
  auto data = parse_checkpoint(std::move(*bytes), path, expected_checksum);
  if (!data.ok()) return Status(data.status().code(), path + ": " + data.status().message());
  return data;
}

Result<CheckpointData> parse_checkpoint(std::string bytes, const std::string& name,
                                        const std::optional<std::string>& expected_checksum) {
  if (expected_checksum) {
    const std::string actual = fnv1a64_hex(bytes);
    if (actual != *expected_checksum)
      return Status::corruption("file checksum " + actual + ", recorded " + *expected_checksum +
                                " (" + std::to_string(bytes.size()) + " bytes)");
  }
  auto kind = checkpoint_header::check(bytes);
  if (!kind.ok()) return kind.status();
  if (*kind == checkpoint_header::ImageKind::kLegacy && !expected_checksum)
    return Status::corruption(
        "no checkpoint header (a file from before checkpoints carried one) and no checksum "
        "recorded in the job store to verify it with: refusing to hand unverified bytes to "
        "HDF5");
  return parse_checkpoint_hdf5_unverified(std::move(bytes), name);
}

CheckpointSearch load_latest_good_checkpoint(Env& env, const std::vector<CheckpointRecord>& records,
                                             const std::string& dir) {
  std::vector<const CheckpointRecord*> order;
  for (const auto& r : records) order.push_back(&r);
  std::stable_sort(order.begin(), order.end(),
                   [](const CheckpointRecord* a, const CheckpointRecord* b) {
                     return a->strain > b->strain;
                   });
  CheckpointSearch out;
  for (const CheckpointRecord* r : order) {
    auto data = read_checkpoint(env, join_path(dir, r->file),
                                r->checksum.empty() ? std::nullopt
                                                    : std::optional<std::string>(r->checksum));
    if (data.ok()) {
      out.record = *r;
      out.data = std::move(*data);
      return out;
    }
    out.skipped.push_back({*r, data.status()});
  }
  return out;
}

Result<CheckpointSearch> load_latest_good_checkpoint_in_dir(Env& env, const std::string& dir) {
  auto records = scan_checkpoints(env, dir, "");
  if (!records.ok()) return records.status();
  // scan_checkpoints hashes the very bytes it would then verify: that proves nothing, so each
  // file must verify by its own header, and a headerless one is refused.
  for (CheckpointRecord& r : *records) r.checksum.clear();
  return load_latest_good_checkpoint(env, *records, dir);
}

}  // namespace lfdem::store
