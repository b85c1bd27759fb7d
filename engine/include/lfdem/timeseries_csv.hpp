// Writes Samples as CSV: a header of sample_columns() names, then one row per Sample.
//
// Values are printed as the shortest text that reads back to the same double, bit for bit
// (lfdem/number_text.hpp),
// and every row is flushed so that a reader (or a crash) sees each output point as it is made.
// The writer holds a reference to the stream; it is not thread-safe.
#pragma once

#include <ostream>
#include <string>

#include "lfdem/sample.hpp"

namespace lfdem {

// "strain,time,..." without a trailing newline.
std::string timeseries_csv_header();
// One row of values in column order, without a trailing newline.
std::string timeseries_csv_row(const Sample& s);

class TimeseriesCsvWriter {
 public:
  // Writes the header line immediately.
  explicit TimeseriesCsvWriter(std::ostream& out);
  // Appends one row and flushes. Returns false if the stream has failed.
  bool write(const Sample& s);

 private:
  std::ostream& out_;
};

}  // namespace lfdem
