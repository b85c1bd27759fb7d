// ResultsFile: results.log (authoritative, fsynced per batch) + results.h5 (derived, in place).
// "results.h5.open" marks results.h5 as possibly torn: it exists from before the writer opens
// results.h5 until after a clean close, and while it exists open() rebuilds results.h5 from
// the log instead of trusting it.
#include "lfdem/store/results_file.hpp"

#include <algorithm>
#include <cmath>

#include "h5_util.hpp"
#include "lfdem/store/layout.hpp"
#include "results_log.hpp"

namespace lfdem::store {

using h5::Handle;

struct ResultsFile::Impl {
  std::shared_ptr<Env> env;
  std::string dir, h5_path, log_path, marker_path, spec;
  FileAttributes attributes;  // set_attributes' so far, also kept in results.h5.attrs
  std::vector<std::string> columns;
  Handle file, group;
  std::vector<Handle> datasets;  // one per column, sample_columns() order
  std::vector<double> strains;   // strain of every committed row (the log's rows)
  std::uint64_t log_bytes = 0;   // known-good length of results.log
  bool h5_ok = false;            // false after an HDF5 failure: rows still go to the log
  bool log_broken = false;       // a failed append could not be rolled back
  bool closed = false;

  static Handle fapl() {
    Handle p(H5Pcreate(H5P_FILE_ACCESS));
    // No flock: readers (h5dump, downloads) must be able to open the file while a job runs;
    // a single writer is guaranteed by the job store's claim instead.
    H5Pset_file_locking(p.get(), 0, 1);
    return p;
  }

  void close_h5() {
    datasets.clear();
    group.reset();
    file.reset();
  }

  Status create_empty(const std::string& path) {
    Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl().get()));
    if (!f.valid()) return h5::error("create " + path);
    std::string names;
    for (const auto& c : columns) names += (names.empty() ? "" : ",") + c;
    for (Status s : {h5::write_text(f.get(), "spec", spec),
                     h5::write_attr(f.get(), "format_version",
                                    static_cast<std::int64_t>(kResultsFormatVersion)),
                     h5::write_attr(f.get(), "columns", names)})
      if (!s.ok()) return s;
    Handle g(H5Gcreate2(f.get(), "timeseries", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    if (!g.valid()) return h5::error("create /timeseries");
    const hsize_t zero = 0, unlimited = H5S_UNLIMITED, chunk = 1024;
    Handle space(H5Screate_simple(1, &zero, &unlimited));
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
    H5Pset_chunk(dcpl.get(), 1, &chunk);
    for (const SampleColumn& col : sample_columns()) {
      Handle ds(H5Dcreate2(g.get(), col.name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                           dcpl.get(), H5P_DEFAULT));
      if (!ds.valid()) return h5::error(std::string("create dataset ") + col.name);
      if (Status s = h5::write_attr(ds.get(), "units", std::string(col.unit)); !s.ok()) return s;
    }
    if (Status s = h5::write_attr(g.get(), "rows", std::uint64_t{0}); !s.ok()) return s;
    if (H5Fflush(f.get(), H5F_SCOPE_LOCAL) < 0) return h5::error("flush " + path);
    return {};
  }

  // Opens results.h5 read-write and returns its "rows" attribute.
  Result<std::uint64_t> open_h5() {
    close_h5();
    file = Handle(H5Fopen(h5_path.c_str(), H5F_ACC_RDWR, fapl().get()));
    if (!file.valid()) return h5::error("open " + h5_path, ErrorCode::kCorruption);
    group = Handle(H5Gopen2(file.get(), "timeseries", H5P_DEFAULT));
    if (!group.valid()) return h5::error("open /timeseries", ErrorCode::kCorruption);
    auto rows = h5::read_attr_uint64(group.get(), "rows");
    if (!rows.ok()) return rows.status();
    for (const SampleColumn& col : sample_columns()) {
      Handle ds(H5Dopen2(group.get(), col.name, H5P_DEFAULT));
      if (!ds.valid()) return h5::error(std::string("open dataset ") + col.name, ErrorCode::kCorruption);
      Handle space(H5Dget_space(ds.get()));
      hsize_t n = 0;
      if (H5Sget_simple_extent_ndims(space.get()) != 1 ||
          H5Sget_simple_extent_dims(space.get(), &n, nullptr) < 0 || n != *rows)
        return Status::corruption(std::string("dataset ") + col.name + " length differs from rows");
      datasets.push_back(std::move(ds));
    }
    return rows;
  }

  // Writes rows [h5_rows, h5_rows + k) of `values` (row-major) and commits the row count.
  Status h5_append(const std::vector<double>& values, std::size_t h5_rows, std::size_t k) {
    const std::size_t ncols = columns.size();
    std::vector<double> column(k);
    const hsize_t start = h5_rows, count = k, total = h5_rows + k;
    Handle mem(H5Screate_simple(1, &count, nullptr));
    for (std::size_t c = 0; c < ncols && k > 0; ++c) {
      for (std::size_t r = 0; r < k; ++r) column[r] = values[r * ncols + c];
      const hid_t ds = datasets[c].get();
      if (H5Dset_extent(ds, &total) < 0) return h5::error("extend " + columns[c]);
      Handle fs(H5Dget_space(ds));
      if (H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, &start, nullptr, &count, nullptr) < 0 ||
          H5Dwrite(ds, H5T_NATIVE_DOUBLE, mem.get(), fs.get(), H5P_DEFAULT, column.data()) < 0)
        return h5::error("write " + columns[c]);
    }
    return commit_rows(total);
  }

  Status h5_resize(std::size_t rows) {
    const hsize_t n = rows;
    for (std::size_t c = 0; c < datasets.size(); ++c)
      if (H5Dset_extent(datasets[c].get(), &n) < 0) return h5::error("shrink " + columns[c]);
    return commit_rows(rows);
  }

  Status commit_rows(std::size_t rows) {
    if (Status s = h5::write_attr(group.get(), "rows", static_cast<std::uint64_t>(rows)); !s.ok())
      return s;
    if (H5Fflush(file.get(), H5F_SCOPE_LOCAL) < 0) return h5::error("flush " + h5_path);
    return {};
  }

  // results.h5 := the log's rows, via a temp file renamed into place.
  Status rebuild(const results_log::Contents& log) {
    close_h5();
    const std::string tmp = h5_path + ".tmp";
    if (Status s = create_empty(tmp); !s.ok()) return s;
    if (Status s = env->sync_file(tmp); !s.ok()) return s;
    if (Status s = env->rename_file(tmp, h5_path); !s.ok()) return s;
    auto rows = open_h5();
    if (!rows.ok()) return rows.status();
    return h5_append(log.values, 0, log.rows);
  }

  Result<std::vector<Sample>> read_h5(std::size_t first) const {
    const std::size_t rows = strains.size(), k = rows - std::min(first, rows);
    std::vector<Sample> out(k);
    if (k == 0) return out;
    const hsize_t start = first, count = k;
    Handle mem(H5Screate_simple(1, &count, nullptr));
    std::vector<double> column(k);
    const auto& cols = sample_columns();
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const hid_t ds = datasets[c].get();
      Handle fs(H5Dget_space(ds));
      if (H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, &start, nullptr, &count, nullptr) < 0 ||
          H5Dread(ds, H5T_NATIVE_DOUBLE, mem.get(), fs.get(), H5P_DEFAULT, column.data()) < 0)
        return h5::error("read " + columns[c]);
      for (std::size_t r = 0; r < k; ++r) out[r].*cols[c].member = column[r];
    }
    return out;
  }
};

namespace {

Result<results_log::Contents> read_log(Env& env, const std::string& path) {
  auto bytes = env.read_file(path);
  if (!bytes.ok()) return bytes.status();
  return results_log::parse(*bytes);
}

}  // namespace

ResultsFile::ResultsFile(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

ResultsFile::~ResultsFile() { (void)close(); }

Result<std::unique_ptr<ResultsFile>> ResultsFile::open(std::shared_ptr<Env> env,
                                                       const std::string& dir,
                                                       const std::string& spec) {
  h5::QuietErrors quiet;
  auto impl = std::make_unique<Impl>();
  Impl& m = *impl;
  m.env = env;
  m.dir = dir;
  m.h5_path = join_path(dir, kResultsFileName);
  m.log_path = join_path(dir, kResultsLogName);
  m.marker_path = m.h5_path + ".open";
  m.spec = spec;
  m.columns = results_log::current_columns();
  ResultsRecovery rec;
  if (Status s = env->create_dirs(dir); !s.ok()) return s;

  if (!env->file_exists(m.log_path)) {
    if (Status s = env->write_file_atomic(m.log_path, results_log::encode_header(m.columns));
        !s.ok())
      return s;
  }
  auto log = read_log(*env, m.log_path);
  if (!log.ok()) return log.status();
  if (log->columns != m.columns) {
    // Written by an older build with fewer columns: rewrite the log in this build's columns
    // (the ones it lacks NaN), atomically, so the job resumes and nothing it holds is lost. A
    // log with a column this build lacks is refused: rewriting it would drop that column.
    auto upgraded = results_log::upgrade(*log, m.columns);
    if (!upgraded.ok())
      return Status::conflict(m.log_path + ": " + upgraded.status().message());
    if (Status s = env->write_file_atomic(m.log_path, upgraded->bytes); !s.ok()) return s;
    rec.note += "results.log rewritten in this build's columns (" + upgraded->added + " NaN before); ";
    log = read_log(*env, m.log_path);
    if (!log.ok()) return log.status();
  }
  if (log->good_bytes < log->file_bytes) {
    // Only the unacknowledged tail of an interrupted append can be torn.
    if (Status s = env->truncate_file(m.log_path, log->good_bytes); !s.ok()) return s;
    rec.log_bytes_dropped = log->file_bytes - log->good_bytes;
    rec.note += "dropped a torn tail of " + std::to_string(rec.log_bytes_dropped) +
                " bytes from results.log; ";
  }
  m.log_bytes = log->good_bytes;
  for (std::size_t r = 0; r < log->rows; ++r) m.strains.push_back(log->values[r * m.columns.size()]);

  bool trusted = env->file_exists(m.h5_path) && !env->file_exists(m.marker_path);
  if (Status s = env->write_file_atomic(m.marker_path, "results.h5 open for writing\n"); !s.ok())
    return s;
  if (trusted) {
    auto rows = m.open_h5();
    if (!rows.ok() || *rows > log->rows) {
      trusted = false;
    } else if (*rows < log->rows) {
      std::vector<double> missing(log->values.begin() + *rows * m.columns.size(), log->values.end());
      if (Status s = m.h5_append(missing, *rows, log->rows - *rows); !s.ok()) return s;
      rec.rows_replayed = log->rows - *rows;
      rec.note += "copied " + std::to_string(rec.rows_replayed) + " rows from results.log; ";
    }
  }
  if (!trusted) {
    if (Status s = m.rebuild(*log); !s.ok()) return s;
    rec.rebuilt_h5 = true;
    rec.rows_replayed = log->rows;
    rec.note += "rebuilt results.h5 from results.log (" + std::to_string(log->rows) + " rows); ";
  }
  // The spec may have changed since the file was made (an extended run).
  if (H5Aexists(m.file.get(), "spec") > 0 && spec.size() < 60000) {
    if (Status s = h5::write_attr(m.file.get(), "spec", spec); !s.ok()) return s;
  }
  m.h5_ok = true;
  auto out = std::unique_ptr<ResultsFile>(new ResultsFile(std::move(impl)));
  out->recovery_ = std::move(rec);
  return out;
}

Status ResultsFile::append(const std::vector<Sample>& rows) {
  std::lock_guard<std::mutex> lock(mu_);
  Impl& m = *impl_;
  if (m.closed) return Status::conflict("results file is closed");
  if (m.log_broken) return Status::io_error(m.log_path + ": unusable after a failed append; reopen");
  double last = m.strains.empty() ? -std::numeric_limits<double>::infinity() : m.strains.back();
  for (const Sample& s : rows) {
    if (!(s.strain > last))
      return Status::invalid("strain: rows must have strictly increasing strain (" +
                             std::to_string(s.strain) + " after " + std::to_string(last) + ")");
    last = s.strain;
  }
  if (rows.empty()) return {};
  const std::vector<double> values = results_log::from_samples(rows);
  const std::string bytes = results_log::encode_records(values, m.columns.size());
  if (Status s = m.env->append_file(m.log_path, bytes, /*sync=*/true); !s.ok()) {
    // Cut any partial write, or later records would sit behind garbage.
    if (!m.env->truncate_file(m.log_path, m.log_bytes).ok()) m.log_broken = true;
    return s;
  }
  // Acknowledged from here on: the rows are durable in the log.
  const std::size_t h5_rows = m.strains.size();
  m.log_bytes += bytes.size();
  for (const Sample& s : rows) m.strains.push_back(s.strain);
  if (m.h5_ok) {
    h5::QuietErrors quiet;
    // An HDF5 failure does not lose rows: results.h5 is rebuilt from the log on next open.
    if (!m.h5_append(values, h5_rows, rows.size()).ok()) m.h5_ok = false;
  }
  return {};
}

Status ResultsFile::truncate_after(double strain) {
  std::size_t keep = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const auto& st = impl_->strains;
    keep = static_cast<std::size_t>(std::upper_bound(st.begin(), st.end(), strain) - st.begin());
  }
  return truncate_rows(keep);
}

Status ResultsFile::truncate_rows(std::uint64_t keep) {
  std::lock_guard<std::mutex> lock(mu_);
  Impl& m = *impl_;
  if (m.closed) return Status::conflict("results file is closed");
  if (keep >= m.strains.size()) return {};
  const std::uint64_t record = (m.columns.size() + 1) * 8;
  const std::uint64_t size = m.log_bytes - (m.strains.size() - keep) * record;
  // Log first: if we die before results.h5 follows, the open-marker makes open() rebuild it.
  if (Status s = m.env->truncate_file(m.log_path, size); !s.ok()) return s;
  m.log_bytes = size;
  m.strains.resize(keep);
  if (m.h5_ok) {
    h5::QuietErrors quiet;
    if (!m.h5_resize(keep).ok()) m.h5_ok = false;
  }
  return {};
}

Result<std::vector<Sample>> ResultsFile::read(double from_strain) const {
  std::lock_guard<std::mutex> lock(mu_);
  const Impl& m = *impl_;
  if (m.closed) return Status::conflict("results file is closed");
  const std::size_t first = static_cast<std::size_t>(
      std::lower_bound(m.strains.begin(), m.strains.end(), from_strain) - m.strains.begin());
  if (!m.h5_ok) return read_timeseries(*m.env, m.dir, from_strain);
  h5::QuietErrors quiet;
  return m.read_h5(first);
}

std::uint64_t ResultsFile::rows() const {
  std::lock_guard<std::mutex> lock(mu_);
  return impl_->strains.size();
}

std::optional<double> ResultsFile::last_strain() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (impl_->strains.empty()) return std::nullopt;
  return impl_->strains.back();
}

Status ResultsFile::set_attributes(const FileAttributes& attributes) {
  std::lock_guard<std::mutex> lock(mu_);
  Impl& m = *impl_;
  if (m.closed) return Status::conflict("results file is closed");
  // Beside the file first: the download copies, made from results.log, read them there.
  merge_attributes(m.attributes, attributes);
  if (Status s = save_attributes_beside(*m.env, m.h5_path, m.attributes); !s.ok()) return s;
  if (!m.h5_ok) return {};  // results.h5 is rebuilt on the next open
  h5::QuietErrors quiet;
  for (const auto& [name, value] : attributes)
    if (Status s = h5::write_attr(m.file.get(), name.c_str(), value); !s.ok()) return s;
  if (H5Fflush(m.file.get(), H5F_SCOPE_LOCAL) < 0) return h5::error("flush " + m.h5_path);
  return {};
}

Status ResultsFile::close() {
  std::lock_guard<std::mutex> lock(mu_);
  Impl& m = *impl_;
  if (m.closed) return Status::conflict("results file is closed");
  m.closed = true;
  h5::QuietErrors quiet;
  bool clean = m.h5_ok && !m.log_broken && H5Fflush(m.file.get(), H5F_SCOPE_LOCAL) >= 0;
  m.close_h5();
  if (!clean) return Status::io_error(m.h5_path + " left for rebuild on the next open");
  if (Status s = m.env->sync_file(m.h5_path); !s.ok()) return s;
  if (Status s = m.env->remove_file(m.marker_path); !s.ok()) return s;
  return m.env->sync_dir(m.dir);
}

Result<std::vector<Sample>> read_timeseries(Env& env, const std::string& dir, double from_strain) {
  const std::string path = join_path(dir, kResultsLogName);
  auto log = read_log(env, path);
  if (!log.ok()) {
    if (log.status().code() == ErrorCode::kNotFound) return std::vector<Sample>{};
    return log.status();
  }
  const std::size_t ncols = log->columns.size();
  std::size_t strain_col = ncols;
  for (std::size_t c = 0; c < ncols; ++c)
    if (log->columns[c] == "strain") strain_col = c;
  if (strain_col == ncols) return Status::corruption(path + ": no strain column");
  std::size_t first = 0;
  while (first < log->rows && log->values[first * ncols + strain_col] < from_strain) ++first;
  return results_log::to_samples(*log, first);
}

Status write_results_copy(std::shared_ptr<Env> env, const std::string& dir,
                          const std::string& spec, const std::string& out_path) {
  h5::QuietErrors quiet;
  const std::string log_path = join_path(dir, kResultsLogName);
  auto log = read_log(*env, log_path);
  if (!log.ok()) return log.status();
  ResultsFile::Impl m;
  m.env = env;
  m.h5_path = out_path;
  m.spec = spec;
  m.columns = results_log::current_columns();
  if (log->columns != m.columns) {
    // An older build's log: the copy has this build's columns, the ones the log lacks NaN.
    auto upgraded = results_log::upgrade(*log, m.columns);
    if (!upgraded.ok())
      return Status::conflict(std::string(kResultsLogName) + ": " + upgraded.status().message());
    auto reread = results_log::parse(upgraded->bytes);
    if (!reread.ok()) return reread.status();
    *log = std::move(*reread);
  }
  if (Status s = m.create_empty(out_path); !s.ok()) return s;
  auto rows = m.open_h5();
  if (!rows.ok()) return rows.status();
  if (Status s = m.h5_append(log->values, 0, log->rows); !s.ok()) return s;
  // The provenance its writer set, which the log does not hold.
  for (const auto& [name, value] : load_attributes_beside(*env, join_path(dir, kResultsFileName)))
    if (Status s = h5::write_attr(m.file.get(), name.c_str(), value); !s.ok()) return s;
  m.close_h5();
  return {};
}

}  // namespace lfdem::store
