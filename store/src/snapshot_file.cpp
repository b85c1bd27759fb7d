// SnapshotFile: snapshots.log (authoritative) + snapshots.h5 (derived, in place).
#include "lfdem/store/snapshot_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>

#include "h5_util.hpp"
#include "lfdem/store/frame_structure.hpp"
#include "snapshot_log.hpp"

namespace lfdem::store {

using h5::Handle;

namespace {

Handle file_access() {
  Handle p(H5Pcreate(H5P_FILE_ACCESS));
  // No flock: h5py must open the file while the job runs; the claim keeps one writer.
  H5Pset_file_locking(p.get(), 0, 1);
  return p;
}

std::string frame_name(std::uint64_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06llu", static_cast<unsigned long long>(k));
  return buf;
}

Result<snapshot_log::Contents> read_log(Env& env, const std::string& path, std::string* bytes_out) {
  auto bytes = env.read_file(path);
  if (!bytes.ok()) return bytes.status();
  auto c = snapshot_log::parse(*bytes);
  if (c.ok() && bytes_out) *bytes_out = std::move(*bytes);
  return c;
}

// One frame as a group of /frames.
Status write_frame_group(hid_t frames, std::uint64_t k, const Frame& f) {
  Handle g(H5Gcreate2(frames, frame_name(k).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!g.valid()) return h5::error("create frame " + frame_name(k));
  const std::pair<const char*, double> scalars[] = {{"strain", f.strain}, {"time", f.time},
                                                    {"shear_rate", f.shear_rate}, {"Lx", f.Lx},
                                                    {"Ly", f.Ly}, {"Lz", f.Lz}, {"shift", f.shift}};
  for (const auto& [name, v] : scalars)
    if (Status s = h5::write_attr(g.get(), name, v); !s.ok()) return s;
  // The structure measures beside the arrays, so h5py users need not recompute them.
  for (const StructureScalar& m : structure_scalars(frame_structure(f)))
    if (Status s = h5::write_attr(g.get(), m.name, m.value); !s.ok()) return s;
  auto put = [&](const char* name, const std::vector<double>& v, int width, std::size_t rows,
                 const char* unit) -> Status {
    std::vector<hsize_t> dims = {rows};
    if (width > 1) dims.push_back(static_cast<hsize_t>(width));
    if (Status s = h5::write_dataset(g.get(), name, v, dims); !s.ok()) return s;
    Handle ds(H5Dopen2(g.get(), name, H5P_DEFAULT));
    return h5::write_attr(ds.get(), "units", std::string(unit));
  };
  for (const auto& fd : frame_particle_fields())
    if (Status s = put(fd.name, f.*fd.member, fd.width, f.particles(), fd.unit); !s.ok()) return s;
  for (const auto& fd : frame_pair_fields())
    if (Status s = put(fd.name, f.*fd.member, fd.width, f.pairs(), fd.unit); !s.ok()) return s;
  for (const auto& fd : frame_particle_int_fields())
    if (Status s = h5::write_dataset(g.get(), fd.name, f.*fd.member, {f.particles()}); !s.ok()) return s;
  for (const auto& fd : frame_pair_int_fields())
    if (Status s = h5::write_dataset(g.get(), fd.name, f.*fd.member, {f.pairs()}); !s.ok()) return s;
  return {};
}

// snapshots.h5 opened read-only, with its /frames group and committed count.
struct H5Reader {
  Handle file, frames;
  std::uint64_t count = 0;
};

Result<H5Reader> open_h5_read(const std::string& path) {
  H5Reader r;
  r.file = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, file_access().get()));
  if (!r.file.valid()) return h5::error("open " + path + " (not an HDF5 file?)", ErrorCode::kCorruption);
  r.frames = Handle(H5Gopen2(r.file.get(), "frames", H5P_DEFAULT));
  if (!r.frames.valid())
    return h5::error(path + " has no group /frames (not a snapshots file)", ErrorCode::kCorruption);
  auto count = h5::read_attr_uint64(r.frames.get(), "count");
  if (!count.ok()) return count.status();
  r.count = *count;
  return r;
}

Result<Frame> read_frame_group(hid_t frames, std::uint64_t k) {
  Handle g(H5Gopen2(frames, frame_name(k).c_str(), H5P_DEFAULT));
  if (!g.valid()) return h5::error("open frame " + frame_name(k), ErrorCode::kCorruption);
  Frame f;
  const std::pair<const char*, double Frame::*> scalars[] = {
      {"strain", &Frame::strain}, {"time", &Frame::time}, {"shear_rate", &Frame::shear_rate},
      {"Lx", &Frame::Lx},         {"Ly", &Frame::Ly},     {"Lz", &Frame::Lz},
      {"shift", &Frame::shift}};
  for (const auto& [name, member] : scalars) {
    auto v = h5::read_attr_double(g.get(), name);
    if (!v.ok()) return v.status();
    f.*member = *v;
  }
  auto doubles = [&](const std::vector<FrameField>& fields) -> Status {
    for (const auto& fd : fields) {
      auto a = h5::read_dataset_double(g.get(), fd.name);
      if (!a.ok()) return a.status();
      f.*fd.member = std::move(a->data);
    }
    return {};
  };
  auto ints = [&](const std::vector<FrameIntField>& fields) -> Status {
    for (const auto& fd : fields) {
      auto a = h5::read_dataset_int32(g.get(), fd.name);
      if (!a.ok()) return a.status();
      f.*fd.member = std::move(a->data);
    }
    return {};
  };
  for (Status s : {doubles(frame_particle_fields()), ints(frame_particle_int_fields()),
                   doubles(frame_pair_fields()), ints(frame_pair_int_fields())})
    if (!s.ok()) return s;
  const std::size_t n = f.radius.size();
  if (f.position.size() != 3 * n || f.species.size() != n)
    return Status::corruption("frame " + frame_name(k) + ": arrays of different lengths");
  return f;
}

}  // namespace

struct SnapshotFile::Impl {
  std::shared_ptr<Env> env;
  std::string dir, h5_path, log_path, marker_path;
  FileAttributes attributes;
  Handle file, frames_group;
  std::vector<snapshot_log::Record> records;  // the log's frames
  std::uint64_t log_bytes = 0;
  bool h5_ok = false, log_broken = false, closed = false;
  std::string note;

  void close_h5() {
    frames_group.reset();
    file.reset();
  }

  Status create_empty(const std::string& path) {
    Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, file_access().get()));
    if (!f.valid()) return h5::error("create " + path);
    for (const auto& [name, value] : attributes)
      if (Status s = h5::write_text(f.get(), name.c_str(), value); !s.ok()) return s;
    if (Status s = h5::write_attr(f.get(), "format_version", static_cast<std::int64_t>(kSnapshotsFormatVersion)); !s.ok())
      return s;
    Handle g(H5Gcreate2(f.get(), "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    if (!g.valid()) return h5::error("create /frames");
    if (Status s = h5::write_attr(g.get(), "count", std::uint64_t{0}); !s.ok()) return s;
    if (H5Fflush(f.get(), H5F_SCOPE_LOCAL) < 0) return h5::error("flush " + path);
    return {};
  }

  Result<std::uint64_t> open_h5() {
    close_h5();
    file = Handle(H5Fopen(h5_path.c_str(), H5F_ACC_RDWR, file_access().get()));
    if (!file.valid()) return h5::error("open " + h5_path, ErrorCode::kCorruption);
    frames_group = Handle(H5Gopen2(file.get(), "frames", H5P_DEFAULT));
    if (!frames_group.valid()) return h5::error("open /frames", ErrorCode::kCorruption);
    return h5::read_attr_uint64(frames_group.get(), "count");
  }

  Status commit_count(std::uint64_t count) {
    if (Status s = h5::write_attr(frames_group.get(), "count", count); !s.ok()) return s;
    if (H5Fflush(file.get(), H5F_SCOPE_LOCAL) < 0) return h5::error("flush " + h5_path);
    return {};
  }

  // Frames [from, records.size()) of the log into snapshots.h5.
  Status h5_append_from_log(std::uint64_t from) {
    std::string bytes;
    auto log = read_log(*env, log_path, &bytes);
    if (!log.ok()) return log.status();
    for (std::uint64_t k = from; k < records.size(); ++k) {
      auto f = snapshot_log::decode(bytes, records[k]);
      if (!f.ok()) return f.status();
      if (Status s = write_frame_group(frames_group.get(), k, *f); !s.ok()) return s;
    }
    return commit_count(records.size());
  }

  Status h5_drop_from(std::uint64_t keep, std::uint64_t count) {
    for (std::uint64_t k = keep; k < count; ++k) {
      const std::string name = frame_name(k);
      if (H5Lexists(frames_group.get(), name.c_str(), H5P_DEFAULT) > 0 &&
          H5Ldelete(frames_group.get(), name.c_str(), H5P_DEFAULT) < 0)
        return h5::error("delete frame " + name);
    }
    return commit_count(keep);
  }

  Status rebuild() {
    close_h5();
    const std::string tmp = h5_path + ".tmp";
    if (Status s = create_empty(tmp); !s.ok()) return s;
    if (Status s = env->sync_file(tmp); !s.ok()) return s;
    if (Status s = env->rename_file(tmp, h5_path); !s.ok()) return s;
    auto count = open_h5();
    if (!count.ok()) return count.status();
    return h5_append_from_log(0);
  }
};

SnapshotFile::SnapshotFile(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SnapshotFile::~SnapshotFile() { (void)close(); }

Result<std::unique_ptr<SnapshotFile>> SnapshotFile::open(std::shared_ptr<Env> env, const std::string& dir,
                                                         const FileAttributes& attributes) {
  h5::QuietErrors quiet;
  auto impl = std::make_unique<Impl>();
  Impl& m = *impl;
  m.env = env;
  m.dir = dir;
  m.h5_path = join_path(dir, kSnapshotsFileName);
  m.log_path = join_path(dir, kSnapshotsLogName);
  m.marker_path = m.h5_path + ".open";
  m.attributes = attributes;
  if (Status s = env->create_dirs(dir); !s.ok()) return s;
  // A first open creates both files: nothing was repaired, so nothing to report.
  const bool fresh = !env->file_exists(m.log_path) && !env->file_exists(m.h5_path);
  if (!env->file_exists(m.log_path))
    if (Status s = env->write_file_atomic(m.log_path, snapshot_log::encode_header()); !s.ok()) return s;
  auto log = read_log(*env, m.log_path, nullptr);
  if (!log.ok()) return log.status();
  if (log->good_bytes < log->file_bytes) {
    if (Status s = env->truncate_file(m.log_path, log->good_bytes); !s.ok()) return s;
    m.note += "dropped a torn tail of " + std::to_string(log->file_bytes - log->good_bytes) +
              " bytes from snapshots.log; ";
  }
  m.log_bytes = log->good_bytes;
  m.records = log->records;

  if (!attributes.empty())
    if (Status s = save_attributes_beside(*env, m.h5_path, attributes); !s.ok()) return s;
  bool trusted = env->file_exists(m.h5_path) && !env->file_exists(m.marker_path);
  if (Status s = env->write_file_atomic(m.marker_path, "snapshots.h5 open for writing\n"); !s.ok()) return s;
  if (trusted) {
    auto count = m.open_h5();
    if (!count.ok() || *count > m.records.size()) {
      trusted = false;
    } else if (*count < m.records.size()) {
      if (Status s = m.h5_append_from_log(*count); !s.ok()) return s;
      m.note += "copied " + std::to_string(m.records.size() - *count) + " frames from snapshots.log; ";
    }
  }
  if (!trusted) {
    if (Status s = m.rebuild(); !s.ok()) return s;
    if (!fresh) m.note += "rebuilt snapshots.h5 from snapshots.log (" + std::to_string(m.records.size()) + " frames); ";
  }
  m.h5_ok = true;
  return std::unique_ptr<SnapshotFile>(new SnapshotFile(std::move(impl)));
}

Status SnapshotFile::append(const Frame& frame) {
  Impl& m = *impl_;
  if (m.closed) return Status::conflict("snapshot file is closed");
  if (m.log_broken) return Status::io_error(m.log_path + ": unusable after a failed append; reopen");
  if (!m.records.empty() && !(frame.strain > m.records.back().strain))
    return Status::invalid("strain: frames must have strictly increasing strain (" + std::to_string(frame.strain) +
                           " after " + std::to_string(m.records.back().strain) + ")");
  const std::string bytes = snapshot_log::encode_record(frame);
  if (Status s = m.env->append_file(m.log_path, bytes, /*sync=*/true); !s.ok()) {
    if (!m.env->truncate_file(m.log_path, m.log_bytes).ok()) m.log_broken = true;
    return s;
  }
  m.records.push_back({frame.strain, m.log_bytes, bytes.size()});
  m.log_bytes += bytes.size();
  if (m.h5_ok) {
    h5::QuietErrors quiet;
    const std::uint64_t k = m.records.size() - 1;
    // An HDF5 failure loses nothing: snapshots.h5 is rebuilt from the log on the next open.
    if (!write_frame_group(m.frames_group.get(), k, frame).ok() || !m.commit_count(k + 1).ok()) m.h5_ok = false;
  }
  return {};
}

Status SnapshotFile::truncate_frames(std::uint64_t keep) {
  Impl& m = *impl_;
  if (m.closed) return Status::conflict("snapshot file is closed");
  if (keep >= m.records.size()) return {};
  const std::uint64_t size = m.records[keep].offset;
  const std::uint64_t count = m.records.size();
  // Log first: if we die before snapshots.h5 follows, the marker makes open() rebuild it.
  if (Status s = m.env->truncate_file(m.log_path, size); !s.ok()) return s;
  m.log_bytes = size;
  m.records.resize(keep);
  if (m.h5_ok) {
    h5::QuietErrors quiet;
    if (!m.h5_drop_from(keep, count).ok()) m.h5_ok = false;
  }
  return {};
}

Status SnapshotFile::truncate_after(double strain) {
  std::uint64_t keep = 0;
  while (keep < impl_->records.size() && impl_->records[keep].strain <= strain) ++keep;
  return truncate_frames(keep);
}

std::uint64_t SnapshotFile::frames() const { return impl_->records.size(); }

std::optional<double> SnapshotFile::last_strain() const {
  if (impl_->records.empty()) return std::nullopt;
  return impl_->records.back().strain;
}

Status SnapshotFile::set_attributes(const FileAttributes& attributes) {
  Impl& m = *impl_;
  if (m.closed) return Status::conflict("snapshot file is closed");
  merge_attributes(m.attributes, attributes);
  // Beside the file too: a download copy, made from the log, reads them there.
  if (Status s = save_attributes_beside(*m.env, m.h5_path, m.attributes); !s.ok()) return s;
  if (!m.h5_ok) return {};  // written when the file is rebuilt
  h5::QuietErrors quiet;
  for (const auto& [name, value] : attributes)
    if (Status s = h5::write_text(m.file.get(), name.c_str(), value); !s.ok()) return s;
  if (H5Fflush(m.file.get(), H5F_SCOPE_LOCAL) < 0) return h5::error("flush " + m.h5_path);
  return {};
}

const std::string& SnapshotFile::recovery_note() const { return impl_->note; }

Status SnapshotFile::close() {
  Impl& m = *impl_;
  if (m.closed) return Status::conflict("snapshot file is closed");
  m.closed = true;
  h5::QuietErrors quiet;
  const bool clean = m.h5_ok && !m.log_broken && H5Fflush(m.file.get(), H5F_SCOPE_LOCAL) >= 0;
  m.close_h5();
  if (!clean) return Status::io_error(m.h5_path + " left for rebuild on the next open");
  if (Status s = m.env->sync_file(m.h5_path); !s.ok()) return s;
  if (Status s = m.env->remove_file(m.marker_path); !s.ok()) return s;
  return m.env->sync_dir(m.dir);
}

namespace {

// Every frame's index and strain from the whole log, each record's checksum checked.
Result<std::vector<SnapshotInfo>> list_by_parse(Env& env, const std::string& path) {
  auto log = read_log(env, path, nullptr);
  if (!log.ok()) return log.status();
  std::vector<SnapshotInfo> out;
  for (std::size_t k = 0; k < log->records.size(); ++k) out.push_back({k, log->records[k].strain});
  return out;
}

std::uint64_t u64_at(const std::string& bytes, std::size_t at) {
  std::uint64_t v = 0;
  std::memcpy(&v, bytes.data() + at, sizeof v);
  return v;
}

}  // namespace

// The frame index without the frames: the header, then 16 bytes per record (its length and its
// strain, the payload's first number), hopping from record to record; a job of 10^4 frames of
// 10^4 particles reads ~160 kB, not its ~10 GB. The walk stops where a record would not fit in
// the file (a torn tail) or its strain does not increase (frames come in strictly increasing
// strain, so a damaged length field ends the walk). The payloads' checksums are left to the
// readers of frames, but for the last record's, checked whole: a tail that fails it (garbage
// left by a power loss, before the next open cuts it) hands the listing to the full parse.
Result<std::vector<SnapshotInfo>> list_snapshots(Env& env, const std::string& dir) {
  const std::string path = join_path(dir, kSnapshotsLogName);
  if (!env.file_exists(path)) return std::vector<SnapshotInfo>{};
  auto size = env.file_size(path);
  if (!size.ok()) return size.status();
  auto opened = env.open_random_access(path);
  if (!opened.ok()) return opened.status();
  RandomAccessFile& file = *opened.value();
  auto first = file.read(0, 12);
  if (!first.ok()) return first.status();
  auto names_len = snapshot_log::header_names_length(*first);
  if (!names_len.ok()) return names_len.status();
  auto header = file.read(0, snapshot_log::header_bytes_for(*names_len));
  if (!header.ok()) return header.status();
  auto header_bytes = snapshot_log::parse_header(*header);
  if (!header_bytes.ok()) return header_bytes.status();

  std::vector<SnapshotInfo> out;
  std::uint64_t pos = *header_bytes, last_pos = 0, last_bytes = 0;
  while (pos <= *size && *size - pos >= snapshot_log::kRecordOverhead + sizeof(double)) {
    auto head = file.read(pos, 16);
    if (!head.ok()) return head.status();
    if (head->size() < 16) break;
    const std::uint64_t len = u64_at(*head, 0);
    double strain = 0;
    std::memcpy(&strain, head->data() + 8, sizeof strain);
    if (len < sizeof(double) || len > *size - pos - snapshot_log::kRecordOverhead) break;
    if (!std::isfinite(strain) || (!out.empty() && !(strain > out.back().strain))) break;
    out.push_back({out.size(), strain});
    last_pos = pos;
    last_bytes = len + snapshot_log::kRecordOverhead;
    pos += last_bytes;
  }
  if (out.empty()) return out;
  auto last = file.read(last_pos, last_bytes);
  if (!last.ok()) return last.status();
  if (!snapshot_log::record_checksum_ok(*last)) return list_by_parse(env, path);
  return out;
}

Result<Frame> read_snapshot(Env& env, const std::string& dir, std::uint64_t index) {
  const std::string path = join_path(dir, kSnapshotsLogName);
  if (!env.file_exists(path)) return Status::not_found("the job has no snapshots");
  std::string bytes;
  auto log = read_log(env, path, &bytes);
  if (!log.ok()) return log.status();
  if (index >= log->records.size())
    return Status::not_found("snapshot " + std::to_string(index) + " does not exist (the job has " +
                             std::to_string(log->records.size()) + ")");
  return snapshot_log::decode(bytes, log->records[index]);
}

namespace {

// The one walk over the log behind read_snapshots and for_each_snapshot: frames [first, last)
// (to the end when last is unset), decoded one at a time from one read of the log.
Status walk_log(Env& env, const std::string& path, std::uint64_t first, std::optional<std::uint64_t> last,
                const SnapshotVisitor& visit) {
  std::string bytes;
  auto log = read_log(env, path, &bytes);
  if (!log.ok()) return log.status();
  const std::uint64_t count = log->records.size();
  if (last && *last > count)
    return Status::not_found("snapshot " + std::to_string(*last - 1) + " does not exist (the job has " +
                             std::to_string(count) + ")");
  for (std::uint64_t k = first; k < last.value_or(count); ++k) {
    auto frame = snapshot_log::decode(bytes, log->records[k]);
    if (!frame.ok()) return frame.status();
    if (Status s = visit(SnapshotInfo{k, log->records[k].strain}, *frame); !s.ok()) return s;
  }
  return Status::ok_status();
}

}  // namespace

Status read_snapshots(Env& env, const std::string& dir, const SnapshotVisitor& visit) {
  const std::string path = join_path(dir, kSnapshotsLogName);
  if (!env.file_exists(path)) return Status::ok_status();
  return walk_log(env, path, 0, std::nullopt, visit);
}

Status for_each_snapshot(Env& env, const std::string& dir, std::uint64_t first, std::uint64_t last,
                         const std::function<Status(std::uint64_t, const Frame&)>& f) {
  const std::string path = join_path(dir, kSnapshotsLogName);
  if (!env.file_exists(path)) return Status::not_found("the job has no snapshots");
  return walk_log(env, path, first, last,
                  [&](const SnapshotInfo& info, const Frame& frame) { return f(info.index, frame); });
}

Status write_snapshots_copy(std::shared_ptr<Env> env, const std::string& dir, const std::string& out_path) {
  h5::QuietErrors quiet;
  SnapshotFile::Impl m;
  m.env = env;
  m.dir = dir;
  m.h5_path = out_path;
  m.log_path = join_path(dir, kSnapshotsLogName);
  m.attributes = load_attributes_beside(*env, join_path(dir, kSnapshotsFileName));
  if (!env->file_exists(m.log_path)) return Status::not_found("the job has no snapshots");
  auto log = read_log(*env, m.log_path, nullptr);
  if (!log.ok()) return log.status();
  m.records = log->records;  // the acknowledged frames: a torn or unfinished tail is left out
  if (Status s = m.create_empty(out_path); !s.ok()) return s;
  auto count = m.open_h5();
  if (!count.ok()) return count.status();
  if (Status s = m.h5_append_from_log(0); !s.ok()) return s;
  m.close_h5();
  return {};
}

Result<std::uint64_t> count_h5_snapshots(const std::string& h5_path) {
  h5::QuietErrors quiet;
  auto r = open_h5_read(h5_path);
  if (!r.ok()) return r.status();
  return r->count;
}

Result<Frame> read_h5_snapshot(const std::string& h5_path, std::uint64_t index) {
  h5::QuietErrors quiet;
  auto r = open_h5_read(h5_path);
  if (!r.ok()) return r.status();
  if (index >= r->count)
    return Status::not_found("snapshot " + std::to_string(index) + " does not exist (the file has " +
                             std::to_string(r->count) + ")");
  return read_frame_group(r->frames.get(), index);
}

}  // namespace lfdem::store
