// extxyz and LAMMPS text dumps of a frame (see frame_export.hpp).
#include "lfdem/store/frame_export.hpp"

#include <cstdio>

namespace lfdem::store {

namespace {

// Shortest text that reads back to the same double.
void num(std::string& out, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  out += buf;
}

void line(std::string& out, std::initializer_list<double> values) {
  bool first = true;
  for (double v : values) {
    if (!first) out += ' ';
    num(out, v);
    first = false;
  }
  out += '\n';
}

std::string extxyz(const Frame& f) {
  const double t = cell_tilt(f);
  std::string out = std::to_string(f.particles()) + "\n";
  out += "Lattice=\"";
  std::string cell;
  line(cell, {f.Lx, 0, 0, 0, f.Ly, 0, t, 0, f.Lz});
  cell.pop_back();
  out += cell;
  out += "\" Properties=species:S:1:pos:R:3:radius:R:1:type:I:1:velocity:R:3:angular_velocity:R:3:"
         "displacement:R:3 pbc=\"T T T\" strain=";
  num(out, f.strain);
  out += " time=";
  num(out, f.time);
  out += " shear_rate=";
  num(out, f.shear_rate);
  out += '\n';
  for (std::size_t i = 0; i < f.particles(); ++i) {
    const bool large = f.species[i] != 0;
    out += large ? "He " : "H ";
    const double* x = &f.position[3 * i];
    const double* v = &f.velocity[3 * i];
    const double* w = &f.angular_velocity[3 * i];
    const double* d = &f.displacement[3 * i];
    std::string row;
    line(row, {x[0], x[1], x[2], f.radius[i]});
    row.pop_back();
    row += large ? " 1 " : " 0 ";
    line(row, {v[0], v[1], v[2], w[0], w[1], w[2], d[0], d[1], d[2]});
    out += row;
  }
  return out;
}

std::string lammps_dump(const Frame& f, std::uint64_t index) {
  const double t = cell_tilt(f);
  std::string out = "ITEM: TIMESTEP\n" + std::to_string(index) + "\nITEM: NUMBER OF ATOMS\n" +
                    std::to_string(f.particles()) + "\nITEM: BOX BOUNDS xy xz yz pp pp pp\n";
  // The bounding box of the tilted cell along x, as LAMMPS writes it (xy = yz = 0).
  line(out, {t < 0 ? t : 0.0, f.Lx + (t > 0 ? t : 0.0), 0.0});
  line(out, {0.0, f.Ly, t});
  line(out, {0.0, f.Lz, 0.0});
  out += "ITEM: ATOMS id type x y z radius vx vy vz wx wy wz\n";
  for (std::size_t i = 0; i < f.particles(); ++i) {
    out += std::to_string(i + 1) + (f.species[i] ? " 2 " : " 1 ");
    const double* x = &f.position[3 * i];
    const double* v = &f.velocity[3 * i];
    const double* w = &f.angular_velocity[3 * i];
    line(out, {x[0], x[1], x[2], f.radius[i], v[0], v[1], v[2], w[0], w[1], w[2]});
  }
  return out;
}

}  // namespace

std::optional<ExportFormat> parse_export_format(const std::string& name) {
  if (name == "extxyz") return ExportFormat::kExtXyz;
  if (name == "lammps-dump") return ExportFormat::kLammpsDump;
  return std::nullopt;
}

const char* export_format_names() { return "extxyz, lammps-dump"; }

double cell_tilt(const Frame& f) { return f.shift > 0.5 * f.Lx ? f.shift - f.Lx : f.shift; }

std::string export_frame(const Frame& frame, ExportFormat format, std::uint64_t index) {
  return format == ExportFormat::kExtXyz ? extxyz(frame) : lammps_dump(frame, index);
}

}  // namespace lfdem::store
