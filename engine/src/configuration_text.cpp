// The reference code's text configuration format (spec §9):
//
//   # np1 np2 vf lx ly lz vf1 vf2 disp
//   # 147 53 0.45 13.9626 13.9626 13.9626 0.225 0.225 0
//   x y z a          (np1 + np2 lines)
//
// disp is the Lees-Edwards shift. Users bring files from that code, so the reader is strict and
// says exactly which line is wrong and why, rather than guessing. A message never quotes the
// file's content (a file the daemon was pointed at may hold anything): only the line number,
// the field and the reason.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lfdem/bounded_file.hpp"
#include "lfdem/configuration.hpp"

namespace lfdem {
namespace {

const std::vector<std::string> kHeaderNames = {"np1", "np2", "vf",  "lx",  "ly",
                                               "lz",  "vf1", "vf2", "disp"};

[[noreturn]] void fail(int line, const std::string& why) {
  throw std::runtime_error("line " + std::to_string(line) + ": " + why);
}

std::vector<std::string> tokens(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

double number(const std::string& tok, int line, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(tok.c_str(), &end);
  if (end == tok.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    fail(line, what + " is not a finite number");
  return v;
}

// Reads the next non-blank line; false at end of input. Strips a trailing CR (DOS files).
bool next_line(std::istream& in, std::string& s, int& line) {
  while (std::getline(in, s)) {
    ++line;
    if (!s.empty() && s.back() == '\r') s.pop_back();
    if (s.find_first_not_of(" \t") != std::string::npos) return true;
  }
  return false;
}

// Tokens of a "# ..." line with the leading '#' removed ("#np1" and "# np1" both accepted).
std::vector<std::string> comment_tokens(const std::string& s) {
  const auto start = s.find_first_not_of(" \t");
  return tokens(s.substr(start + 1));
}

bool is_comment(const std::string& s) {
  const auto start = s.find_first_not_of(" \t");
  return start != std::string::npos && s[start] == '#';
}

}  // namespace

Configuration read_text_configuration(std::istream& in) {
  const std::string expected = "'# np1 np2 vf lx ly lz vf1 vf2 disp'";
  int line = 0;
  std::string s;
  if (!next_line(in, s, line)) fail(line + 1, "empty file: missing header " + expected);
  if (!is_comment(s)) fail(line, "missing header " + expected);
  const std::vector<std::string> names = comment_tokens(s);
  // Older files of the reference code omit disp; the shift is then zero.
  const bool names_ok = (names.size() == kHeaderNames.size() ||
                         names.size() == kHeaderNames.size() - 1) &&
                        std::equal(names.begin(), names.end(), kHeaderNames.begin());
  if (!names_ok) fail(line, "header must be " + expected);

  if (!next_line(in, s, line)) fail(line + 1, "file ends before the header values line");
  if (!is_comment(s)) fail(line, "expected the header values line '# np1 np2 ...'");
  const std::vector<std::string> vals = comment_tokens(s);
  if (vals.size() != names.size())
    fail(line, "expected " + std::to_string(names.size()) + " header values, found " +
                   std::to_string(vals.size()));
  std::vector<double> v;
  for (std::size_t k = 0; k < vals.size(); ++k) v.push_back(number(vals[k], line, names[k]));
  for (int k = 0; k < 2; ++k) {
    if (v[k] < 0 || v[k] != std::floor(v[k]) || v[k] > 1e8)
      fail(line, names[k] + " must be a non-negative integer");
  }
  Configuration c;
  for (int k = 0; k < 3; ++k) {
    c.box[k] = v[3 + k];
    if (!(c.box[k] > 0)) fail(line, "bad box: " + names[3 + k] + " must be > 0");
  }
  const double disp = v.size() > 8 ? v[8] : 0.0;
  // A shift outside [0, Lx) is the same geometry; store its canonical representative.
  c.lees_edwards_shift = disp - c.box[0] * std::floor(disp / c.box[0]);
  if (c.lees_edwards_shift >= c.box[0]) c.lees_edwards_shift = 0;

  const long expected_count = static_cast<long>(v[0]) + static_cast<long>(v[1]);
  if (expected_count > max_particles())
    fail(line, "np1 + np2 must be at most " + std::to_string(max_particles()) +
                   " particles (the most this machine's memory holds)");
  const std::string count_text = "np1 + np2 = " + std::to_string(expected_count);
  while (next_line(in, s, line)) {
    if (static_cast<long>(c.radii.size()) == expected_count)
      fail(line, "more particle lines than " + count_text);
    if (is_comment(s)) fail(line, "unexpected comment line among the particle lines");
    const std::vector<std::string> t = tokens(s);
    if (t.size() != 4)
      fail(line, "expected 4 values 'x y z a', found " + std::to_string(t.size()));
    const double x = number(t[0], line, "x");
    const double y = number(t[1], line, "y");
    const double z = number(t[2], line, "z");
    const double a = number(t[3], line, "radius");
    if (!(a > 0)) fail(line, "non-positive radius");
    c.positions.push_back({x, y, z});
    c.radii.push_back(a);
  }
  if (in.bad()) fail(line, "read error");
  if (static_cast<long>(c.radii.size()) != expected_count)
    fail(line, "file ends after " + std::to_string(c.radii.size()) + " particles, expected " +
                   count_text);
  return c;
}

Configuration read_text_configuration_file(const std::string& path) {
  const BoundedRead file = read_bounded_regular_file(path, kMaxConfigurationBytes);
  if (!file.ok) throw std::runtime_error(path + ": " + file.reason);
  try {
    return read_text_configuration_string(file.content);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

Configuration read_text_configuration_string(const std::string& text) {
  if (text.size() > kMaxConfigurationBytes)
    throw std::runtime_error("is larger than " + std::to_string(kMaxConfigurationBytes) + " bytes");
  std::istringstream in(text);
  return read_text_configuration(in);
}

void write_text_configuration(std::ostream& out, const Configuration& c) {
  // np1 counts the smallest species, as the reference's generator writes small particles first.
  double a_min = 0;
  for (double a : c.radii) a_min = (a_min == 0 || a < a_min) ? a : a_min;
  constexpr double kPi = 3.14159265358979323846;
  long n1 = 0, n2 = 0;
  double v1 = 0, v2 = 0;
  for (double a : c.radii) {
    const double vol = 4 * kPi / 3 * a * a * a;
    if (a == a_min) {
      ++n1;
      v1 += vol;
    } else {
      ++n2;
      v2 += vol;
    }
  }
  const double box_volume = c.box[0] * c.box[1] * c.box[2];
  char buf[512];
  out << "# np1 np2 vf lx ly lz vf1 vf2 disp\n";
  // %.17g makes the round trip exact.
  std::snprintf(buf, sizeof buf, "# %ld %ld %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", n1, n2,
                (v1 + v2) / box_volume, c.box[0], c.box[1], c.box[2], v1 / box_volume,
                v2 / box_volume, c.lees_edwards_shift);
  out << buf;
  for (int i = 0; i < c.size(); ++i) {
    const auto& p = c.positions[i];
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g\n", p[0], p[1], p[2], c.radii[i]);
    out << buf;
  }
}

}  // namespace lfdem
