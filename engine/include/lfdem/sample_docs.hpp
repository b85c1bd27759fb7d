// What each time-series column means, for people: the README's column table is generated from
// here and sample_columns() (tests/engine/test_sample_docs.cpp checks it), and the daemon's
// "unknown column" answer lists the columns with the closest match.
//
// Axes: x is the flow direction, y the vorticity direction, z the velocity-gradient direction.
#pragma once

#include <string>

namespace lfdem {

// The meaning of column `name`, "" for a name sample_columns() lacks or that has no text yet
// (a test requires one for every column).
std::string column_description(const std::string& name);
// The Markdown table (name, unit, meaning) of every column, in CSV order, newline-terminated.
std::string sample_columns_markdown();
// "unknown column etar (closest: eta_r); the columns are strain, time, ..." for a name that is
// not a column.
std::string unknown_column_reason(const std::string& name);

}  // namespace lfdem
