#include "lfdem/timeseries_csv.hpp"

#include "lfdem/number_text.hpp"

namespace lfdem {

std::string timeseries_csv_header() {
  std::string h;
  for (const SampleColumn& c : sample_columns()) {
    if (!h.empty()) h += ',';
    h += c.name;
  }
  return h;
}

std::string timeseries_csv_row(const Sample& s) {
  std::string row;
  for (const SampleColumn& c : sample_columns()) {
    if (!row.empty()) row += ',';
    row += shortest_text(s.*(c.member));
  }
  return row;
}

TimeseriesCsvWriter::TimeseriesCsvWriter(std::ostream& out) : out_(out) {
  out_ << timeseries_csv_header() << '\n';
  out_.flush();
}

bool TimeseriesCsvWriter::write(const Sample& s) {
  out_ << timeseries_csv_row(s) << '\n';
  out_.flush();
  return static_cast<bool>(out_);
}

}  // namespace lfdem
