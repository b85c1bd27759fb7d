// A CSV file with a header line, read whole into named numeric columns: the input of the
// lfdem fit commands (timeseries.csv, a sweep's table). Blank lines and lines starting with '#'
// are skipped. Every error names the file, the line and the column. Not thread-safe.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace lfdem::cli {

class CsvTable {
 public:
  // The file's header and rows; nothing and `error` set when it cannot be read, has no header,
  // or a row has another number of cells than the header.
  static std::optional<CsvTable> read(const std::string& path, std::string& error);

  const std::vector<std::string>& columns() const { return columns_; }
  std::optional<std::size_t> column(const std::string& name) const;
  std::string column_list() const;  // "strain, time, ..." for messages
  std::size_t rows() const { return cells_.size(); }
  int line_of(std::size_t row) const { return lines_[row]; }

  // Cell (row, col) as a finite number; nothing and `error` set ("FILE:LINE: column NAME: 'x'
  // is not a number") otherwise.
  std::optional<double> number(std::size_t row, std::size_t col, std::string& error) const;

 private:
  std::string path_;
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> cells_;
  std::vector<int> lines_;  // the file line of each row, from 1
};

}  // namespace lfdem::cli
