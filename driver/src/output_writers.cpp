// The time-series writers (output_writer.hpp): results.log + results.h5, and timeseries.csv.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <utility>

#include "lfdem/driver/output_writer.hpp"
#include "lfdem/driver/store_errors.hpp"
#include "lfdem/timeseries_csv.hpp"

namespace lfdem::driver {
namespace {

class ResultsWriter final : public OutputWriter {
 public:
  explicit ResultsWriter(std::unique_ptr<store::ResultsFile> file) : file_(std::move(file)) {}

  Status rewind(std::uint64_t rows, double) override {
    return from_store(file_->truncate_rows(rows), rows > 0
                                                      ? "cannot truncate the results after the checkpoint"
                                                      : "cannot reset the results");
  }
  Status write(const Sample& row, const Simulation&) override {
    return from_store(file_->append({row}), "cannot append to the results");
  }
  Result<std::vector<Sample>> rows_kept() override {
    auto kept = file_->read();
    if (!kept.ok()) return from_store(kept.status(), "cannot read the results back").error();
    return std::move(kept).value();
  }
  std::uint64_t rows() const override { return file_->rows(); }
  Status stamp(const Provenance& p) override {
    return from_store(file_->set_attributes(p.attributes()), "cannot write the results' provenance");
  }
  Status close() override { return from_store(file_->close(), "cannot close the results"); }

 private:
  std::unique_ptr<store::ResultsFile> file_;
};

class CsvWriter final : public OutputWriter {
 public:
  CsvWriter(std::ostream& out, std::string path) : csv_(out), out_(out), path_(std::move(path)) {}

  Status rewind(std::uint64_t rows, double) override {
    if (rows > 0) return Error::internal("timeseries.csv cannot resume a run");
    return {};
  }
  Status write(const Sample& row, const Simulation&) override {
    if (!csv_.write(row)) return Error::io("cannot write " + path_);
    ++rows_;
    return {};
  }
  std::uint64_t rows() const override { return rows_; }
  // provenance.json beside the CSV, replaced whole (temporary file, rename).
  Status stamp(const Provenance& p) override {
    const std::string side = sidecar_path();
    const std::string tmp = side + ".tmp";
    {
      std::ofstream f(tmp, std::ios::trunc);
      if (!(f << p.json_text()) || !f.flush()) return Error::io("cannot write " + tmp);
    }
    if (std::rename(tmp.c_str(), side.c_str()) != 0) return Error::io("cannot write " + side);
    return {};
  }
  Status close() override {
    out_.flush();
    if (!out_) return Error::io("cannot write " + path_);
    return {};
  }

 private:
  std::string sidecar_path() const {
    const auto slash = path_.rfind('/');
    return (slash == std::string::npos ? std::string() : path_.substr(0, slash + 1)) + "provenance.json";
  }
  TimeseriesCsvWriter csv_;
  std::ostream& out_;
  std::string path_;
  std::uint64_t rows_ = 0;
};

// Frames at the output rows on the snapshot spacing. Rows land exactly on multiples of
// output.every_strain, and the spacing is a whole number of those (the spec checks it), so a
// row is on the spacing when its strain is within rounding of a multiple.
class SnapshotWriter final : public OutputWriter {
 public:
  SnapshotWriter(std::unique_ptr<store::SnapshotFile> file, double every, bool contacts)
      : file_(std::move(file)), every_(every), contacts_(contacts) {}

  Status rewind(std::uint64_t rows, double strain) override {
    // The frames up to the checkpoint's strain were written from the same states; later ones
    // are written again by this attempt.
    const store::Status s = rows > 0 ? file_->truncate_after(strain + tolerance(strain)) : file_->truncate_frames(0);
    return from_store(s, "cannot cut the snapshots back to the checkpoint");
  }
  Status write(const Sample& row, const Simulation& sim) override {
    const double k = std::round(row.strain / every_);
    if (std::fabs(row.strain - k * every_) > tolerance(row.strain)) return {};
    Frame frame = sim.frame();
    if (!contacts_) {
      for (const auto& f : frame_pair_fields()) (frame.*f.member).clear();
      for (const auto& f : frame_pair_int_fields()) (frame.*f.member).clear();
    }
    return from_store(file_->append(frame), "cannot append a snapshot");
  }
  std::uint64_t rows() const override { return file_->frames(); }
  Status stamp(const Provenance& p) override {
    return from_store(file_->set_attributes(p.attributes()), "cannot write the snapshots' provenance");
  }
  Status close() override { return from_store(file_->close(), "cannot close the snapshots"); }

 private:
  static double tolerance(double strain) { return 1e-9 * std::max(1.0, std::fabs(strain)); }
  std::unique_ptr<store::SnapshotFile> file_;
  double every_;
  bool contacts_;
};

}  // namespace

Result<std::unique_ptr<OutputWriter>> open_snapshot_writer(std::shared_ptr<store::Env> env,
                                                           const std::string& dir, const RunSpec& spec,
                                                           const store::FileAttributes& attributes,
                                                           std::string* note) {
  if (note) note->clear();
  if (!(spec.snapshot_every_strain > 0)) return std::unique_ptr<OutputWriter>();
  auto file = store::SnapshotFile::open(std::move(env), dir, attributes);
  if (!file.ok()) return from_store(file.status(), "cannot open the snapshot file").error();
  if (note) *note = file.value()->recovery_note();
  return std::unique_ptr<OutputWriter>(std::make_unique<SnapshotWriter>(
      std::move(file).value(), spec.snapshot_every_strain, spec.snapshot_contacts));
}

Result<std::unique_ptr<OutputWriter>> open_results_writer(std::shared_ptr<store::Env> env,
                                                          const std::string& dir,
                                                          const std::string& spec_text,
                                                          std::string* note) {
  auto results = store::ResultsFile::open(std::move(env), dir, spec_text);
  if (!results.ok()) return from_store(results.status(), "cannot open the results file").error();
  const store::ResultsRecovery& rec = results.value()->recovery();
  if (note) *note = rec.rows_replayed > 0 || rec.log_bytes_dropped > 0 ? rec.note : std::string();
  return std::unique_ptr<OutputWriter>(std::make_unique<ResultsWriter>(std::move(results).value()));
}

std::unique_ptr<OutputWriter> make_csv_writer(std::ostream& out, std::string path) {
  return std::make_unique<CsvWriter>(out, std::move(path));
}

}  // namespace lfdem::driver
