// Frames in the text formats particle viewers read (OVITO, ASE, VMD, LAMMPS tools). Pure
// functions; thread-safe.
//
//   extxyz       extended XYZ, one block per frame: the count, then a comment line with
//                Lattice="Lx 0 0  0 Ly 0  t 0 Lz" (the sheared cell: the Lees-Edwards shift t
//                as the tilt of the gradient vector, taken into (-Lx/2, Lx/2]), pbc="T T T",
//                strain, time and shear_rate, and Properties naming the columns:
//                species (the placeholder symbols H for small and He for large, so that ASE
//                accepts them), pos, radius, type (0 small, 1 large), velocity,
//                angular_velocity and displacement.
//   lammps-dump  a LAMMPS text dump per frame with a triclinic box (xy = yz = 0, xz = t) and
//                the columns id type x y z radius vx vy vz wx wy wz (type 1 small, 2 large;
//                TIMESTEP is the frame index).
// Units as in the frame (lengths a_s, velocities a_s/t0, angular velocities 1/t0).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "lfdem/frame.hpp"

namespace lfdem::store {

enum class ExportFormat { kExtXyz, kLammpsDump };

// "extxyz" or "lammps-dump"; nothing otherwise.
std::optional<ExportFormat> parse_export_format(const std::string& name);
const char* export_format_names();  // "extxyz, lammps-dump", for messages

// The tilt of the sheared cell: the shift taken into (-Lx/2, Lx/2].
double cell_tilt(const Frame& frame);

// One frame in `format`; `index` is its snapshot index (the dump's TIMESTEP).
std::string export_frame(const Frame& frame, ExportFormat format, std::uint64_t index);

}  // namespace lfdem::store
