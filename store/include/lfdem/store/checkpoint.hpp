// Checkpoint files: one HDF5 file per committed checkpoint, holding the engine's full
// EngineState (arrays as datasets, scalars as attributes) plus the run spec, the code
// version, the strain, the format version and a content checksum in root attributes.
//
// Layout of `<data-dir>/jobs/<id>/ckpt-<strain %010.4f>.h5` (see store/README.md):
//   bytes 0-511 the HDF5 user block, holding the store's header (HDF5, h5py and h5dump skip
//               it): magic "LFDEMCKP", header version, user block size, the file's length and
//               the FNV-1a 64 of every byte after the user block (src/checkpoint_header.hpp).
//               The reader checks it before HDF5 parses a byte, so no unverified bytes reach
//               libhdf5 (which a corrupt image can drive to allocate gigabytes).
//   attributes  format_version, code_version, spec, strain, content_checksum,
//               state_version, lees_edwards_shift, state_strain, time, dt, shear_rate,
//               max_contact_velocity, steps, output_index, rng_state; the provenance:
//               job_id, spec_hash, host, executor, started_at, finished_at (the time this
//               checkpoint was written)
//   datasets    positions (N,3), radii (N), displacement (N,3), box (3),
//               pair_i (P), pair_j (P), pair_contact (P), pair_stretch (P,3)
//
// The file is built in memory and committed through Env::write_file_atomic (temp file,
// fsync, rename, fsync of the directory). Only after write_checkpoint returns ok may the
// caller record it with JobStore::record_checkpoint. Free functions, no shared state:
// thread-safe.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lfdem/state.hpp"
#include "lfdem/store/checksum.hpp"
#include "lfdem/store/env.hpp"
#include "lfdem/store/file_attributes.hpp"
#include "lfdem/store/job_store.hpp"
#include "lfdem/store/status.hpp"

namespace lfdem::store {

inline constexpr int kCheckpointFormatVersion = 1;

struct CheckpointData {
  EngineState state;
  std::string spec;          // run spec JSON text
  std::string code_version;  // e.g. "0.1.0+<git>"
  double strain = 0;         // equals state.strain
  int format_version = kCheckpointFormatVersion;
  // The run's provenance (file_attributes.hpp), root text attributes outside the content
  // checksum (the header's checksum covers them); code_version is the member above. A file
  // written before they existed reads back without them.
  FileAttributes provenance;
};

struct CheckpointWritten {
  std::string file;      // name inside the job directory
  std::string path;      // full path
  double strain = 0;
  std::uint64_t bytes = 0;
  std::string checksum;  // whole-file "fnv1a64:<16 hex>", to record in the job store
};

// "ckpt-00001.0000.h5" for strain 1.
std::string checkpoint_file_name(double strain);

// Writes and commits the checkpoint of `state` into `job_dir` (created if missing).
// On error nothing has replaced an existing file of the same name.
Result<CheckpointWritten> write_checkpoint(Env& env, const std::string& job_dir,
                                           const EngineState& state, const std::string& spec,
                                           const std::string& code_version,
                                           const FileAttributes& provenance = {});

// Reads and validates, in order: when `expected_checksum` is given (the one recorded in the
// job store), the whole-file checksum; the header (magic, version, length, checksum of the
// HDF5 part); only then HDF5: the file opens, the format version matches, every dataset is
// present with consistent lengths, the content checksum matches. A file without a header
// (written before the header existed; it starts with the HDF5 signature) is read only when
// `expected_checksum` vouches for it, and refused otherwise. kCorruption or kNotFound name the
// problem, prefixed with the path; a header failure says "checkpoint header: ...".
Result<CheckpointData> read_checkpoint(Env& env, const std::string& path,
                                       const std::optional<std::string>& expected_checksum =
                                           std::nullopt);

// read_checkpoint on bytes already in memory, every check included (the fuzz target
// fuzz/checkpoint_reader feeds it). `name` only labels the in-memory file.
Result<CheckpointData> parse_checkpoint(std::string bytes, const std::string& name,
                                        const std::optional<std::string>& expected_checksum =
                                            std::nullopt);

struct SkippedCheckpoint {
  CheckpointRecord record;
  Status why;
};

struct CheckpointSearch {
  std::optional<CheckpointRecord> record;  // the checkpoint chosen, none if no good one
  std::optional<CheckpointData> data;      // set together with record
  std::vector<SkippedCheckpoint> skipped;  // newer ones that failed validation, newest first
};

// Tries `records` from the highest strain down and returns the first that validates against
// its recorded checksum, with every one skipped on the way and why. No good checkpoint is not
// an error: record and data are then empty (and skipped says why, if there were any).
CheckpointSearch load_latest_good_checkpoint(Env& env,
                                             const std::vector<CheckpointRecord>& records,
                                             const std::string& job_dir);

// The same search for a worker without the job store (`lfdem worker`): every ckpt-*.h5 in
// `job_dir` (scan_checkpoints), each verified by its own header alone, since nothing recorded
// vouches for it; a headerless file is skipped as corruption. Err only if listing fails.
Result<CheckpointSearch> load_latest_good_checkpoint_in_dir(Env& env, const std::string& job_dir);

}  // namespace lfdem::store
