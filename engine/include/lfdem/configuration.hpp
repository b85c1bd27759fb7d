// A particle configuration: positions, radii and the periodic box. Plain data.
// Lengths in a_s. Positions lie in [0, L) on each axis.
#pragma once

#include <array>
#include <iosfwd>
#include <string>
#include <vector>

#include "lfdem/config.hpp"
#include "lfdem/run_control.hpp"

namespace lfdem {

struct Configuration {
  std::vector<std::array<double, 3>> positions;
  std::vector<double> radii;
  std::array<double, 3> box{0, 0, 0};  // Lx, Ly, Lz
  double lees_edwards_shift = 0.0;     // delta_x in [0, Lx)
  int size() const { return static_cast<int>(radii.size()); }
};

// Particle counts of spec §9 for (N, phi, delta, zeta).
struct SpeciesCounts {
  int small = 0;
  int large = 0;
  double box_side = 0;  // cube side L
};
SpeciesCounts species_counts(const GenerateParams& p);

// Random bidisperse configuration with overlaps relaxed away (spec §9). Deterministic in seed.
// An Error when p is invalid (kInvalidArgument, naming the parameter), when the relaxation does
// not converge (kNumerical: phi too dense for the size ratio), or when `stop` (polled between
// relaxation chunks, run_control.hpp) answered true (kInterrupted). Never throws for its input.
Result<Configuration> generate_bidisperse(const GenerateParams& p, const StopRequest& stop = {});

// Reference-code text format: "# np1 np2 vf lx ly lz vf1 vf2 disp" header line, a line of those
// values, then "x y z a" per particle. Throws std::runtime_error naming the line and the reason.
Configuration read_text_configuration(std::istream& in);
// The file is read with read_bounded_regular_file (a regular file of at most
// kMaxConfigurationBytes); the string form reads text already in memory (an inline
// configuration). Messages give the line number and the reason, never the file's content.
Configuration read_text_configuration_file(const std::string& path);
Configuration read_text_configuration_string(const std::string& text);
void write_text_configuration(std::ostream& out, const Configuration& c);

// Empty string if the configuration is usable: every particle inside the box, positive radii,
// no two particles overlapping. Otherwise the reason, naming the particle(s).
std::string check_configuration(const Configuration& c);

}  // namespace lfdem
