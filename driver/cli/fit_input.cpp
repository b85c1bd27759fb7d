// Reading the fit commands' CSV files (fit_input.hpp).
#include "fit_input.hpp"

#include <cmath>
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

// RFC 4180 cells of one line (a quoted cell holding a line break is not supported: the sweep
// table's cells have none).
std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cur.push_back('"'), ++i;
      else if (c == '"') quoted = false;
      else cur.push_back(c);
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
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

std::optional<CsvFile> read_csv(const std::string& path, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = "cannot read " + path;
    return std::nullopt;
  }
  CsvFile f;
  f.path = path;
  bool have_header = false;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::vector<std::string> cells = split_cells(t);
    if (!have_header) {
      f.header = std::move(cells);
      f.header_line = number;
      have_header = true;
      continue;
    }
    if (cells.size() != f.header.size()) {
      error = path + ":" + std::to_string(number) + ": " + std::to_string(cells.size()) +
              " cells, the header has " + std::to_string(f.header.size());
      return std::nullopt;
    }
    f.rows.push_back(std::move(cells));
    f.lines.push_back(number);
  }
  if (!have_header) {
    error = path + ": no header line";
    return std::nullopt;
  }
  return f;
}

bool has_column(const CsvFile& f, const std::string& name) {
  for (const auto& h : f.header)
    if (h == name) return true;
  return false;
}

std::optional<std::size_t> column_index(const CsvFile& f, const std::string& name) {
  for (std::size_t i = 0; i < f.header.size(); ++i)
    if (f.header[i] == name) return i;
  return std::nullopt;
}

std::optional<double> cell_number(const CsvFile& f, std::size_t row, std::size_t col, std::string& error) {
  const std::string& cell = f.rows[row][col];
  const std::optional<double> x = to_double(cell);
  if (!x)
    error = f.path + ":" + std::to_string(f.lines[row]) + ": column " + f.header[col] + ": '" + cell +
            "' is not a finite number";
  return x;
}

std::string column_list(const CsvFile& f) {
  std::string out;
  for (const std::string& c : f.header) out += (out.empty() ? "" : ", ") + c;
  return out;
}

bool is_sweep_table(const CsvFile& f) {
  using C = analysis::FlowTableColumns;
  return has_column(f, C::kPhi) && has_column(f, C::kEta);
}

std::optional<std::vector<std::vector<double>>> plain_columns(
    const CsvFile& f, const std::vector<std::string>& required,
    const std::vector<std::string>& optional_columns, std::string& error) {
  std::vector<long> index;
  for (const auto& name : required) {
    long at = -1;
    for (std::size_t i = 0; i < f.header.size() && at < 0; ++i)
      if (f.header[i] == name) at = static_cast<long>(i);
    if (at < 0) {
      std::string all;
      for (const auto& r : required) all += (all.empty() ? "" : ", ") + r;
      error = f.path + ":" + std::to_string(f.header_line) + ": the header has no column " +
              name + " (it needs " + all +
              ", or is a sweep table from lfdemctl sweep table --csv)";
      return std::nullopt;
    }
    index.push_back(at);
  }
  for (const auto& name : optional_columns) {
    long at = -1;
    for (std::size_t i = 0; i < f.header.size() && at < 0; ++i)
      if (f.header[i] == name) at = static_cast<long>(i);
    index.push_back(at);
  }
  std::vector<std::vector<double>> out;
  for (std::size_t r = 0; r < f.rows.size(); ++r) {
    std::vector<double> v;
    for (std::size_t k = 0; k < index.size(); ++k) {
      const bool optional = k >= required.size();
      if (index[k] < 0) {
        v.push_back(NAN);
        continue;
      }
      const std::string& cell = f.rows[r][index[k]];
      if (optional && cell.empty()) {
        v.push_back(NAN);
        continue;
      }
      const auto x = cell_number(f, r, static_cast<std::size_t>(index[k]), error);
      if (!x) return std::nullopt;
      v.push_back(*x);
    }
    out.push_back(std::move(v));
  }
  return out;
}

analysis::FlowTableRead sweep_points(const CsvFile& f) {
  return analysis::read_flow_table(f.header, f.rows);
}

std::optional<analysis::FitWeights> weights_flag(const std::string& value) {
  if (value.empty()) return analysis::FitWeights::kAuto;
  if (value == "se") return analysis::FitWeights::kStdError;
  if (value == "none") return analysis::FitWeights::kNone;
  return std::nullopt;
}

}  // namespace lfdem::cli
