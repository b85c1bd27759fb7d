// lfdem export snapshots.h5 --format extxyz|lammps-dump -o OUT [--frames FIRST:LAST]: a job's
// frames in a text format particle viewers read (store/frame_export.hpp says what each holds).
//
// The frames come from snapshots.log when it lies beside a file named snapshots.h5 (the
// authoritative copy, safe to read while the job still appends), else from the HDF5 file
// itself (a copy handed on alone). OUT is written whole to OUT.tmp and renamed, so a failed
// export never leaves half a trajectory under the name asked for.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "lfdem/store/frame_export.hpp"
#include "lfdem/store/snapshot_file.hpp"

namespace lfdem::cli {
namespace {

int fail(const std::string& message, int code) {
  std::fprintf(stderr, "error: %s\n", message.c_str());
  return code;
}

struct FrameRange {
  std::uint64_t first = 0, last = 0;  // [first, last)
};

// FIRST:LAST as a Python slice of the frame indices (to_gsd.py reads it the same way): FIRST
// included, LAST not, either may be left out; "K" alone is frame K. An empty selection is an
// error rather than an empty file.
std::optional<FrameRange> parse_frames(const std::string& text, std::uint64_t count, std::string& why) {
  const std::string range = count ? "0.." + std::to_string(count - 1) : "none";
  const std::string has = " (the file has " + std::to_string(count) + " frames: " + range + ")";
  auto index = [&](const std::string& s, std::uint64_t if_empty) -> std::optional<std::uint64_t> {
    if (s.empty()) return if_empty;
    const std::optional<long long> n = to_integer(s);
    if (!n || *n < 0) {
      why = "'" + s + "' is not a frame index (an integer >= 0)";
      return std::nullopt;
    }
    return static_cast<std::uint64_t>(*n);
  };
  FrameRange r;
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    const auto k = index(text, 0);
    if (!k) return std::nullopt;
    if (text.empty() || *k >= count) {
      why = "frame " + text + " does not exist" + has;
      return std::nullopt;
    }
    return FrameRange{*k, *k + 1};
  }
  const auto first = index(text.substr(0, colon), 0);
  if (!first) return std::nullopt;
  const auto last = index(text.substr(colon + 1), count);
  if (!last) return std::nullopt;
  r.first = *first;
  r.last = std::min(*last, count);
  if (r.first >= r.last) {
    why = "'" + text + "' selects no frame" + has;
    return std::nullopt;
  }
  return r;
}

}  // namespace

int export_command(const std::vector<std::string>& args) {
  std::string input, format_name, out_path, frames_text = ":";
  CLI::App app("Write the frames of a job's snapshots.h5 in a format particle viewers read:\n"
               "extxyz (extended XYZ: Lattice of the sheared cell with the Lees-Edwards shift as\n"
               "the tilt, per-particle species, radius, velocity; ASE, OVITO) or lammps-dump (a\n"
               "LAMMPS text dump with a triclinic box; OVITO, LAMMPS tools). Lengths in a_s.\n"
               "Reads snapshots.log beside snapshots.h5 when present (safe while the job runs).\n"
               "Exit status: 0 success, 1 the output could not be written, 2 bad usage or input.",
               "lfdem export");
  app.add_option("SNAPSHOTS.h5", input, "the job's snapshots.h5")->required();
  app.add_option("--format", format_name, std::string("the output format: ") + store::export_format_names())
      ->required();
  app.add_option("-o,--out", out_path, "the output file OUT (all selected frames, one after another)")
      ->required();
  app.add_option("--frames", frames_text,
                 "FIRST:LAST, the frame indices as a Python slice (LAST excluded; '3:' from frame 3 "
                 "on, '5' frame 5 alone)")
      ->capture_default_str();
  if (const std::optional<int> rc = parse_command_line(app, args)) return *rc;

  const std::optional<store::ExportFormat> format = store::parse_export_format(format_name);
  if (!format)
    return fail("--format: '" + format_name + "' is not a format (one of " + store::export_format_names() +
                    ")",
                kExitUsage);
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(input, ec)) return fail("SNAPSHOTS.h5: cannot read " + input, kExitUsage);

  // The log when it is there, else the HDF5 file.
  const fs::path dir = fs::path(input).parent_path();
  const bool from_log = fs::path(input).filename() == store::kSnapshotsFileName &&
                        fs::is_regular_file(dir / store::kSnapshotsLogName, ec);
  const std::shared_ptr<store::Env> env = store::make_posix_env();
  const std::string job_dir = dir.empty() ? "." : dir.string();
  std::uint64_t count = 0;
  if (from_log) {
    auto list = store::list_snapshots(*env, job_dir);
    if (!list.ok()) return fail("SNAPSHOTS.h5: " + list.status().to_string(), kExitUsage);
    count = list->size();
  } else {
    auto n = store::count_h5_snapshots(input);
    if (!n.ok()) return fail("SNAPSHOTS.h5: " + n.status().message(), kExitUsage);
    count = *n;
  }
  std::string why;
  const std::optional<FrameRange> range = parse_frames(frames_text, count, why);
  if (!range) return fail("--frames: " + why, kExitUsage);

  const std::string tmp = out_path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return fail("-o: cannot write " + tmp, kExitFailed);
    auto put = [&](std::uint64_t k, const Frame& frame) -> store::Status {
      out << store::export_frame(frame, *format, k);
      return {};
    };
    store::Status read;
    if (from_log) {
      read = store::for_each_snapshot(*env, job_dir, range->first, range->last, put);
    } else {
      for (std::uint64_t k = range->first; k < range->last && read.ok(); ++k) {
        auto frame = store::read_h5_snapshot(input, k);
        read = frame.ok() ? put(k, *frame) : frame.status();
      }
    }
    if (!read.ok()) {
      out.close();
      fs::remove(tmp, ec);
      return fail("SNAPSHOTS.h5: " + read.message(), kExitUsage);
    }
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      return fail("-o: cannot write " + tmp, kExitFailed);
    }
  }
  fs::rename(tmp, out_path, ec);
  if (ec) return fail("-o: cannot rename " + tmp + " to " + out_path + ": " + ec.message(), kExitFailed);
  std::fprintf(stderr, "wrote %llu frames (%llu..%llu) of %s to %s as %s\n",
               static_cast<unsigned long long>(range->last - range->first),
               static_cast<unsigned long long>(range->first),
               static_cast<unsigned long long>(range->last - 1), input.c_str(), out_path.c_str(),
               format_name.c_str());
  return kExitOk;
}

}  // namespace lfdem::cli
