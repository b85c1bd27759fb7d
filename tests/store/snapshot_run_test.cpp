// Snapshots of a real engine run through snapshots.h5: a frame read back from the file holds
// the positions of the engine's exported state at that strain to the last bit, and
// examples/to_gsd.py turns the file into a GSD trajectory that Debian's gsd.hoomd reads back.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "lfdem/configuration.hpp"
#include "lfdem/simulation.hpp"
#include "lfdem/store/snapshot_file.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

TEST(SnapshotRun, FramesHoldTheEngineStateAndConvertToGsd) {
  GenerateParams g;
  g.particles = 60;
  g.phi = 0.5;
  g.size_ratio = 2;
  g.large_fraction = 0.5;
  g.seed = 9;
  RunConfig cfg;
  cfg.control = {ControlMode::Stress, 5.0};
  cfg.target_strain = 0.06;
  cfg.output.every_strain = 0.02;
  auto sim_owned = Simulation::create(cfg, generate_bidisperse(g).value()).value();
  Simulation& sim = *sim_owned;
  testing::TempDir dir;
  auto opened = SnapshotFile::open(make_posix_env(), dir.path(), {{"spec", "{}"}});
  LFDEM_ASSERT_OK(opened);
  std::vector<std::vector<double>> exported;
  Sample s;
  ASSERT_TRUE(sim.sample_now(s).ok());
  while (true) {
    LFDEM_ASSERT_OK((*opened)->append(sim.frame()));
    exported.push_back(sim.export_state().positions);
    if (sim.finished()) break;
    ASSERT_TRUE(sim.advance(s).ok());
  }
  LFDEM_ASSERT_OK((*opened)->close());
  auto env = make_posix_env();
  for (std::size_t k = 0; k < exported.size(); ++k) {
    auto f = read_snapshot(*env, dir.path(), k);
    LFDEM_ASSERT_OK(f);
    EXPECT_EQ(f->position, exported[k]) << "frame " << k;
  }
  ASSERT_EQ(exported.size(), 4u);

  const std::string python = LFDEM_SYSTEM_PYTHON;
  if (python.empty() || std::system((python + " -c 'import gsd.hoomd, h5py' 2>/dev/null").c_str()) != 0) {
    if (std::getenv("CI")) FAIL() << "python3 with gsd and h5py (python3-gsd, python3-h5py) is required under CI";
    GTEST_SKIP() << "python3-gsd not installed";
  }
  const std::string out = dir.file("out.txt"), gsd = dir.file("t.gsd");
  std::ofstream(dir.file("check.py")) << R"PY(
import sys
import numpy as np
import h5py, gsd.hoomd
h5, path = sys.argv[1], sys.argv[2]
f = h5py.File(h5, "r")
t = gsd.hoomd.open(path, mode="rb")
assert len(t) == f["frames"].attrs["count"] == 4, len(t)
for k, snap in enumerate(t):
    fr = f["frames"]["%06d" % k]
    lx, ly, lz, shift = (float(fr.attrs[n]) for n in ("Lx", "Ly", "Lz", "shift"))
    tilt = shift - lx if shift > lx / 2 else shift
    box = snap.configuration.box
    assert np.allclose(box[:3], [lx, ly, lz]) and abs(box[4] * lz - tilt) < 1e-5, (box, shift)
    assert snap.particles.N == 60 and list(snap.particles.types) == ["small", "large"]
    assert np.array_equal(snap.particles.typeid, fr["species"][:])
    assert np.allclose(snap.particles.diameter, 2 * fr["radius"][:])
    # The same points moved by half the box (HOOMD's cell is centred on the origin), up to
    # lattice vectors of the sheared cell, and inside HOOMD's cell.
    p, q = snap.particles.position.astype(float), fr["position"][:]
    d = q - np.array([lx / 2, ly / 2, lz / 2]) - p
    n3 = np.round(d[:, 2] / lz); d[:, 2] -= n3 * lz; d[:, 0] -= n3 * tilt
    d[:, 1] -= np.round(d[:, 1] / ly) * ly; d[:, 0] -= np.round(d[:, 0] / lx) * lx
    assert np.abs(d).max() < 1e-4, np.abs(d).max()
    assert np.all(np.abs(p[:, 2]) <= lz / 2 + 1e-4)
print("gsd ok")
)PY";
  const std::string cmd = python + " " + LFDEM_SOURCE_DIR "/examples/to_gsd.py " + dir.file(kSnapshotsFileName) +
                          " -o " + gsd + " > " + out + " 2>&1 && " + python + " " + dir.file("check.py") + " " +
                          dir.file(kSnapshotsFileName) + " " + gsd + " >> " + out + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("wrote 4 frames"), std::string::npos) << text;
  EXPECT_NE(text.find("gsd ok"), std::string::npos) << text;
}

}  // namespace
}  // namespace lfdem::store
