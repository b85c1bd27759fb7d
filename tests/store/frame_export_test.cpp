// The exported formats read back by a reader nobody here wrote: Debian's python3-ase reads
// extxyz and LAMMPS text dumps to the same positions, cell and radii.
#include "lfdem/store/frame_export.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "lfdem/store/status.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

Frame random_frame(std::uint64_t seed, double shift) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Frame f;
  f.strain = 0.5 * seed;
  f.time = seed;
  f.shear_rate = 0.7;
  f.Lx = 12.5, f.Ly = 11.25, f.Lz = 13.0, f.shift = shift;
  const double L[3] = {f.Lx, f.Ly, f.Lz};
  for (int i = 0; i < 40; ++i) {
    for (int c = 0; c < 3; ++c) {
      f.position.push_back(u(rng) * L[c]);
      f.velocity.push_back(u(rng) - 0.5);
      f.angular_velocity.push_back(u(rng) - 0.5);
      f.displacement.push_back(10 * (u(rng) - 0.5));
    }
    f.species.push_back(i % 3 == 0);
    f.radius.push_back(i % 3 == 0 ? 1.4 : 1.0);
  }
  return f;
}

TEST(FrameExport, ParsesFormatNames) {
  EXPECT_EQ(parse_export_format("extxyz"), ExportFormat::kExtXyz);
  EXPECT_EQ(parse_export_format("lammps-dump"), ExportFormat::kLammpsDump);
  EXPECT_FALSE(parse_export_format("xyz").has_value());
}

TEST(FrameExport, TiltIsTheShiftNearestZero) {
  Frame f;
  f.Lx = 10;
  f.shift = 3;
  EXPECT_EQ(cell_tilt(f), 3);
  f.shift = 8;
  EXPECT_EQ(cell_tilt(f), -2);
}

TEST(FrameExport, AseReadsBothFormatsBack) {
  const std::string python = LFDEM_SYSTEM_PYTHON;
  if (python.empty() || std::system((python + " -c 'import ase.io' 2>/dev/null").c_str()) != 0) {
    if (std::getenv("CI")) FAIL() << "python3 with ase (python3-ase) is required under CI";
    GTEST_SKIP() << "python3-ase not installed";
  }
  testing::TempDir dir;
  const Frame frames[2] = {random_frame(1, 2.0), random_frame(2, 9.0)};
  std::string xyz, dump, expect;
  for (int k = 0; k < 2; ++k) {
    xyz += export_frame(frames[k], ExportFormat::kExtXyz, k);
    dump += export_frame(frames[k], ExportFormat::kLammpsDump, k);
  }
  std::ofstream(dir.file("f.xyz")) << xyz;
  std::ofstream(dir.file("f.dump")) << dump;
  // The expected values, written as text the script compares against.
  std::ostringstream ref;
  ref.precision(17);
  for (const Frame& f : frames) {
    ref << f.Lx << ' ' << f.Ly << ' ' << f.Lz << ' ' << cell_tilt(f) << '\n';
    for (std::size_t i = 0; i < f.particles(); ++i)
      ref << f.position[3 * i] << ' ' << f.position[3 * i + 1] << ' ' << f.position[3 * i + 2] << ' '
          << f.radius[i] << ' ' << f.species[i] << '\n';
  }
  std::ofstream(dir.file("ref.txt")) << ref.str();
  std::ofstream(dir.file("check.py")) << R"PY(
import sys
import numpy as np
import ase.io
d = sys.argv[1]
ref = [l.split() for l in open(d + "/ref.txt")]
blocks, k = [], 0
while k < len(ref):
    L = list(map(float, ref[k])); rows = np.array(ref[k + 1:k + 41], dtype=float)
    blocks.append((L, rows)); k += 41
def check(name, images, radii):
    assert len(images) == 2, (name, len(images))
    for (L, rows), atoms, r in zip(blocks, images, radii):
        cell = np.array([[L[0], 0, 0], [0, L[1], 0], [L[3], 0, L[2]]])
        assert np.allclose(atoms.cell.array, cell, atol=1e-12), (name, atoms.cell.array, cell)
        assert np.allclose(atoms.get_positions(), rows[:, :3], atol=1e-9), name
        assert np.allclose(r, rows[:, 3], atol=0), name
        assert list(atoms.pbc) == [True] * 3, name
    print(name, "ok")
x = ase.io.read(d + "/f.xyz", index=":", format="extxyz")
check("extxyz", x, [a.arrays["radius"] for a in x])
assert [int(v) for v in x[0].arrays["type"]] == [int(v) for v in blocks[0][1][:, 4]]
m = ase.io.read(d + "/f.dump", index=":", format="lammps-dump-text")
# ASE keeps only LAMMPS compute/fix columns as arrays, so the radius column is read directly.
lines = open(d + "/f.dump").read().split("ITEM: ATOMS")[1:]
radii = [np.array([float(r.split()[5]) for r in b.strip().splitlines()[1:41]]) for b in lines]
check("lammps-dump", m, radii)
assert list(m[1].get_atomic_numbers()[:3]) == [2, 1, 1]
)PY";
  const std::string out = dir.file("out.txt");
  const int rc = std::system((python + " " + dir.file("check.py") + " " + dir.path() + " > " + out + " 2>&1").c_str());
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(rc, 0) << text;
  EXPECT_EQ(text, "extxyz ok\nlammps-dump ok\n");
}

}  // namespace
}  // namespace lfdem::store
