// Numbers as people read them, written once for every CSV and table lfdem prints.
//
// shortest_text: the shortest decimal text that reads back (strtod) to the same double, bit for
// bit (std::to_chars' shortest round trip): 0.52, not 0.52000000000000002. For files.
// significant_text: `digits` significant digits in one notation for a column of a human-facing
// table: fixed while the decimal exponent stays within [-4, digits + 2), else scientific, trailing
// zeros dropped in both (496.7 and 110 print as "496.7" and "110", not "1.1e+02").
#pragma once

#include <string>

namespace lfdem {

std::string shortest_text(double v);
std::string significant_text(double v, int digits = 4);

}  // namespace lfdem
