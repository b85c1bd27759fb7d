#include "csv_table.hpp"

#include <fstream>

#include "args.hpp"

namespace lfdem::cli {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      cells.push_back(trim(cur));
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  cells.push_back(trim(cur));
  return cells;
}

}  // namespace

std::optional<CsvTable> CsvTable::read(const std::string& path, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = "cannot read " + path;
    return std::nullopt;
  }
  CsvTable t;
  t.path_ = path;
  bool have_header = false;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    std::vector<std::string> cells = split_cells(s);
    if (!have_header) {
      t.columns_ = std::move(cells);
      have_header = true;
      continue;
    }
    if (cells.size() != t.columns_.size()) {
      error = path + ":" + std::to_string(number) + ": " + std::to_string(cells.size()) +
              " cells, the header has " + std::to_string(t.columns_.size());
      return std::nullopt;
    }
    t.cells_.push_back(std::move(cells));
    t.lines_.push_back(number);
  }
  if (!have_header) {
    error = path + ": no header line";
    return std::nullopt;
  }
  return t;
}

std::optional<std::size_t> CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i] == name) return i;
  return std::nullopt;
}

std::string CsvTable::column_list() const {
  std::string out;
  for (const std::string& c : columns_) out += (out.empty() ? "" : ", ") + c;
  return out;
}

std::optional<double> CsvTable::number(std::size_t row, std::size_t col, std::string& error) const {
  const std::string& cell = cells_[row][col];
  const std::optional<double> v = to_double(cell);
  if (!v)
    error = path_ + ":" + std::to_string(lines_[row]) + ": column " + columns_[col] + ": '" + cell +
            "' is not a finite number";
  return v;
}

}  // namespace lfdem::cli
