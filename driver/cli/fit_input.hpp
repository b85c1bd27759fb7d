// The input files of lfdem fit-jamming, fit-wyart-cates and fit-relaxation (the one CSV reader
// of driver/cli): a CSV with a header line, either a sweep table as `lfdemctl sweep table --csv`
// (GET /v1/sweeps/{id}/table?format=csv) writes it, lfdem's timeseries.csv, or a plain file of
// the named columns. Blank lines and lines starting with '#' are skipped;
// cells may be quoted ("a,b", "" for a quote), as the sweep table quotes its error cells.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lfdem/analysis/flow_table.hpp"

namespace lfdem::cli {

struct CsvFile {
  std::string path;
  std::vector<std::string> header;
  int header_line = 0;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;  // the file line of each row
};

// Reads the file; an error (unreadable, no header, a row of the wrong width) names the line.
std::optional<CsvFile> read_csv(const std::string& path, std::string& error);

bool has_column(const CsvFile& f, const std::string& name);
// "strain, time, ..." for messages.
std::string column_list(const CsvFile& f);
// The index of column `name` in the header, if it has one.
std::optional<std::size_t> column_index(const CsvFile& f, const std::string& name);
// Cell (row, col) as a finite number; nothing and `error` set ("FILE:LINE: column NAME: 'x' is
// not a finite number") otherwise.
std::optional<double> cell_number(const CsvFile& f, std::size_t row, std::size_t col, std::string& error);
// True for a sweep table (it has configuration.generate.phi and eta_r_mean).
bool is_sweep_table(const CsvFile& f);

// The numbers of the named columns of a plain file, one vector per row; `optional_columns`
// may be absent (NaN then) or empty in a row (NaN). An error names the line and column.
std::optional<std::vector<std::vector<double>>> plain_columns(
    const CsvFile& f, const std::vector<std::string>& required,
    const std::vector<std::string>& optional_columns, std::string& error);

// The sweep table's fitted rows (analysis::read_flow_table).
analysis::FlowTableRead sweep_points(const CsvFile& f);

// "--weights se|none" -> FitWeights (kAuto when empty); nullopt for another word.
std::optional<analysis::FitWeights> weights_flag(const std::string& value);

}  // namespace lfdem::cli
