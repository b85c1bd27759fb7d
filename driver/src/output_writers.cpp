// The time-series writers (output_writer.hpp): results.log + results.h5, and timeseries.csv.
#include <utility>

#include "lfdem/driver/output_writer.hpp"
#include "lfdem/driver/store_errors.hpp"
#include "lfdem/timeseries_csv.hpp"

namespace lfdem::driver {
namespace {

class ResultsWriter final : public OutputWriter {
 public:
  explicit ResultsWriter(std::unique_ptr<store::ResultsFile> file) : file_(std::move(file)) {}

  Status rewind(std::uint64_t rows) override {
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
  Status close() override { return from_store(file_->close(), "cannot close the results"); }

 private:
  std::unique_ptr<store::ResultsFile> file_;
};

class CsvWriter final : public OutputWriter {
 public:
  CsvWriter(std::ostream& out, std::string path) : csv_(out), out_(out), path_(std::move(path)) {}

  Status rewind(std::uint64_t rows) override {
    if (rows > 0) return Error::internal("timeseries.csv cannot resume a run");
    return {};
  }
  Status write(const Sample& row, const Simulation&) override {
    if (!csv_.write(row)) return Error::io("cannot write " + path_);
    ++rows_;
    return {};
  }
  std::uint64_t rows() const override { return rows_; }
  Status close() override {
    out_.flush();
    if (!out_) return Error::io("cannot write " + path_);
    return {};
  }

 private:
  TimeseriesCsvWriter csv_;
  std::ostream& out_;
  std::string path_;
  std::uint64_t rows_ = 0;
};

}  // namespace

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
