// The particle snapshots of one job, kept twice like its time series (store/README.md):
//
//   snapshots.log  append-only binary log, one checksummed record per Frame, fsynced per
//                  frame: the authoritative copy. A frame is acknowledged once append()
//                  returns ok, and then survives kill -9 and power loss; a torn last record
//                  (a kill in the middle of a frame) is cut off on the next open.
//   snapshots.h5   the same frames for users (h5py, h5dump): group /frames with one group per
//                  frame, "000000", "000001", ..., each holding the frame's arrays as datasets
//                  (vectors as N x 3 or P x 3) with "units" attributes, and the attributes
//                  strain, time, shear_rate, Lx, Ly, Lz, shift and the structure measures of
//                  frame_structure.hpp (psi_small, ..., contacts_ll); /frames attribute "count" (the
//                  committed frames); root attributes from the caller (spec, code version, ...)
//                  and "format_version". Written in place and flushed after every frame; a
//                  crash can tear it, so open() rebuilds it from the log whenever the previous
//                  writer did not close it cleanly ("snapshots.h5.open" marks that).
//
// Frames must come in strictly increasing strain, so a resumed run cannot duplicate one.
// One writer per job directory (the job's claim); readers use list_snapshots/read_snapshot,
// which read the log and are safe while a writer appends. The object is not thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lfdem/frame.hpp"
#include "lfdem/store/env.hpp"
#include "lfdem/store/file_attributes.hpp"
#include "lfdem/store/status.hpp"

namespace lfdem::store {

inline constexpr int kSnapshotsFormatVersion = 1;
inline constexpr const char* kSnapshotsFileName = "snapshots.h5";
inline constexpr const char* kSnapshotsLogName = "snapshots.log";


struct SnapshotInfo {
  std::uint64_t index = 0;  // position in the file, from 0
  double strain = 0;
};

class SnapshotFile {
 public:
  static Result<std::unique_ptr<SnapshotFile>> open(std::shared_ptr<Env> env, const std::string& job_dir,
                                                    const FileAttributes& attributes);
  ~SnapshotFile();  // close()s, ignoring errors
  SnapshotFile(const SnapshotFile&) = delete;
  SnapshotFile& operator=(const SnapshotFile&) = delete;

  // Log + fsync (the acknowledgement point), then snapshots.h5 + flush. kInvalidArgument,
  // nothing written, unless the frame's strain exceeds the last one's.
  Status append(const Frame& frame);
  // Writes (or replaces) root attributes of snapshots.h5; a rebuild from the log writes them too.
  Status set_attributes(const FileAttributes& attributes);
  // Keeps the first `keep` frames (resume: the frames a lost run wrote after its checkpoint).
  Status truncate_frames(std::uint64_t keep);
  // Keeps the frames with strain <= strain.
  Status truncate_after(double strain);

  std::uint64_t frames() const;
  std::optional<double> last_strain() const;
  // What open() repaired, empty when nothing: "dropped a torn tail of ...; rebuilt ...".
  const std::string& recovery_note() const;

  Status close();

 private:
  struct Impl;
  explicit SnapshotFile(std::unique_ptr<Impl> impl);
  friend Status write_snapshots_copy(std::shared_ptr<Env> env, const std::string& job_dir,
                                     const std::string& out_path);
  std::unique_ptr<Impl> impl_;
};

// The frames of the job in `job_dir`, from its log (empty when it has none): its frame index
// only, the header and 16 bytes per frame (plus the last frame, checked whole), never the
// frames' arrays; a tail that fails its checksum is left out as by the full parse.
Result<std::vector<SnapshotInfo>> list_snapshots(Env& env, const std::string& job_dir);
// Frame `index` of the job; kNotFound past the last one.
Result<Frame> read_snapshot(Env& env, const std::string& job_dir, std::uint64_t index);
// Every frame of the job, in order, from one read of its log (a job with none visits none):
// what a reader of all frames uses instead of read_snapshot per index, which re-reads the
// log each time. Frames are decoded one at a time, so only one is held besides the log's
// bytes. A visit that returns an error stops the walk, and that error is returned.
using SnapshotVisitor = std::function<Status(const SnapshotInfo&, const Frame&)>;
Status read_snapshots(Env& env, const std::string& job_dir, const SnapshotVisitor& visit);
// Frames [first, last) of the job, from one read of the log, each handed to `f` in order
// (stops at the first error, its own or f's). kNotFound when last is past the log's end.
Status for_each_snapshot(Env& env, const std::string& job_dir, std::uint64_t first, std::uint64_t last,
                         const std::function<Status(std::uint64_t index, const Frame&)>& f);

// Writes to `out_path` a snapshots.h5 made afresh from the job's snapshots.log (checksummed,
// the authoritative copy) with the root attributes its writer kept beside snapshots.h5: what a
// download serves, as results.h5's (write_results_copy), so a snapshots.h5 torn or changed on
// disk is never sent. Safe while a SnapshotFile appends (its unacknowledged frame is left out).
// kNotFound when the job has no snapshots.log.
Status write_snapshots_copy(std::shared_ptr<Env> env, const std::string& job_dir,
                            const std::string& out_path);

// snapshots.h5 itself, for a copy handed on without its log (lfdem export): the committed
// frame count (/frames "count") and frame `index`. kCorruption when `h5_path` is not a
// snapshots file, kNotFound past the last frame. Not safe against a writer mid-frame (use the
// log readers above for a running job).
Result<std::uint64_t> count_h5_snapshots(const std::string& h5_path);
Result<Frame> read_h5_snapshot(const std::string& h5_path, std::uint64_t index);

}  // namespace lfdem::store
