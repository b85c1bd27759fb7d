// Numbers as people read them, written once for every CSV and table lfdem, lfdemd and lfdemctl
// print. Header-only (target lfdem_text), so the client shares it without linking the engine.
//
// shortest_text: the shortest decimal text that reads back (strtod) to the same double, bit for
// bit (std::to_chars' shortest round trip): 0.52, not 0.52000000000000002. For files.
// significant_text: `digits` significant digits in one notation for a column of a human-facing
// table: fixed while the decimal exponent stays within [-4, digits + 2), else scientific, trailing
// zeros dropped in both (496.7 and 110 print as "496.7" and "110", not "1.1e+02").
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

namespace lfdem {

inline std::string significant_text(double v, int digits = 4);

inline std::string shortest_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

inline std::string significant_text(double v, int digits) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  if (v == 0) return "0";
  // Trailing zeros of the digits (and a bare point) are dropped in both notations.
  auto trim = [](std::string s) {
    const auto e = s.find('e');
    std::string tail = e == std::string::npos ? "" : s.substr(e);
    s = s.substr(0, e);
    if (s.find('.') != std::string::npos) {
      while (s.back() == '0') s.pop_back();
      if (s.back() == '.') s.pop_back();
    }
    return s + tail;
  };
  char buf[48];
  const int exponent = static_cast<int>(std::floor(std::log10(std::fabs(v))));
  if (exponent < -4 || exponent >= digits + 2) {
    std::snprintf(buf, sizeof buf, "%.*e", digits - 1, v);
    return trim(buf);
  }
  // Fixed notation with as many decimals as the significant digits need, so 110 never turns
  // into 1.1e+02 beside 496.7.
  const int decimals = std::max(0, digits - 1 - exponent);
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return trim(buf);
}

// A mean beside its standard error, to the error's precision: the error with two significant
// digits, the mean to the same decimal place (4.3 +- 6.1, 38.9 +- 5.2, 1270 +- 790), not
// 4.346 +- 6.1. Without a positive finite error, the mean's four significant digits.
inline std::string mean_text(double mean, double error) {
  if (!std::isfinite(mean) || !std::isfinite(error) || !(error > 0)) return significant_text(mean);
  const int place = static_cast<int>(std::floor(std::log10(error))) - 1;  // the error's 2nd digit
  if (place < -12 || std::fabs(mean) >= 1e15) return significant_text(mean);
  char buf[64];
  if (place >= 0) {
    const double unit = std::pow(10.0, place);
    std::snprintf(buf, sizeof buf, "%.0f", std::round(mean / unit) * unit);
  } else {
    std::snprintf(buf, sizeof buf, "%.*f", -place, mean);
  }
  std::string s = buf;
  return s == "-0" ? "0" : s.rfind("-0.", 0) == 0 && s.find_first_not_of("-0.") == std::string::npos
                               ? s.substr(1)
                               : s;
}

}  // namespace lfdem
