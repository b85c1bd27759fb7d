// The microstructure commands of the real lfdem binary (issue 16): lfdem export, lfdem
// fit-relaxation, the contacts-by-pair-type columns of timeseries.csv, and the snapshots of
// `lfdem worker` against its checkpoints at the same strain.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"

#include "lfdem/store/checkpoint.hpp"
#include "lfdem/store/frame_structure.hpp"
#include "lfdem/store/snapshot_file.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using lfdem::testing::Outcome;
using lfdem::testing::slurp;

// timeseries.csv as name -> column.
std::map<std::string, std::vector<double>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream h(line);
  for (std::string c; std::getline(h, c, ',');) names.push_back(c);
  std::map<std::string, std::vector<double>> out;
  while (std::getline(in, line)) {
    std::stringstream r(line);
    std::size_t k = 0;
    for (std::string c; std::getline(r, c, ',');) out[names.at(k++)].push_back(std::stod(c));
  }
  return out;
}

class Micro : public lfdem::testing::LfdemCliTest {
 protected:
  // A dense 60-particle run with contacts, snapshots every 0.02 strain to strain 0.1.
  json dense_spec() {
    const Outcome g = lfdem("generate --particles 60 --phi 0.56 --size-ratio 1.4 --large-fraction 0.5 "
                            "--seed 5 -o conf.dat");
    EXPECT_EQ(g.status, 0) << g.err;
    return json::parse(R"({"configuration": {"file": "conf.dat"}, "control": {"stress": 20},
                           "strain": 0.1, "output": {"every_strain": 0.01,
                           "snapshot_every_strain": 0.02}})");
  }

};

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST_F(Micro, HelpListsEveryFlag) {
  const std::pair<std::string, std::vector<std::string>> cases[] = {
      {"export --help", {"SNAPSHOTS.h5", "--format", "extxyz, lammps-dump", "--out", "--frames"}},
      {"fit-relaxation --help", {"FILE.csv", "--column", "--strain-min", "--strain-max", "--json"}},
      {"--help", {"lfdem export SNAPSHOTS.h5", "lfdem fit-relaxation FILE.csv"}},
  };
  for (const auto& [args, flags] : cases) {
    const Outcome o = lfdem(args);
    EXPECT_EQ(o.status, 0) << args << ": " << o.err;
    for (const std::string& f : flags) EXPECT_NE(o.out.find(f), std::string::npos) << args << " lacks " << f;
  }
}

TEST_F(Micro, ExportWritesTheSelectedFramesFromTheLogOrTheHdf5File) {
  write("spec.json", dense_spec().dump());
  ASSERT_EQ(lfdem("run spec.json --out out").status, 0);
  const Outcome x = lfdem("export out/snapshots.h5 --format extxyz -o all.xyz");
  ASSERT_EQ(x.status, 0) << x.err;
  const std::string xyz = slurp(dir_ / "all.xyz");
  EXPECT_EQ(count(xyz, "Lattice=\""), 6);  // strain 0, 0.02, ..., 0.1
  EXPECT_FALSE(fs::exists(dir_ / "all.xyz.tmp"));

  const Outcome d = lfdem("export out/snapshots.h5 --format lammps-dump --frames 1:3 -o some.dump");
  ASSERT_EQ(d.status, 0) << d.err;
  const std::string dump = slurp(dir_ / "some.dump");
  EXPECT_EQ(count(dump, "ITEM: TIMESTEP\n"), 2);
  EXPECT_EQ(dump.rfind("ITEM: TIMESTEP\n1\n", 0), 0u) << dump.substr(0, 40);
  EXPECT_NE(dump.find("ITEM: TIMESTEP\n2\n"), std::string::npos);
  EXPECT_EQ(count(dump, "ITEM: BOX BOUNDS xy xz yz pp pp pp\n"), 2);
  ASSERT_EQ(lfdem("export out/snapshots.h5 --format lammps-dump --frames 4 -o one.dump").status, 0);
  EXPECT_EQ(count(slurp(dir_ / "one.dump"), "ITEM: TIMESTEP\n4\n"), 1);

  // A copy of snapshots.h5 alone (no log beside it) reads the same frames from HDF5.
  fs::create_directories(dir_ / "copy");
  fs::copy_file(dir_ / "out/snapshots.h5", dir_ / "copy/frames.h5");
  ASSERT_EQ(lfdem("export copy/frames.h5 --format extxyz -o copy.xyz").status, 0);
  EXPECT_EQ(slurp(dir_ / "copy.xyz"), xyz);
}

TEST_F(Micro, ExportErrorsNameTheFlag) {
  write("spec.json", dense_spec().dump());
  ASSERT_EQ(lfdem("run spec.json --out out").status, 0);
  struct Case {
    std::string args, says;
  };
  const Case cases[] = {
      {"out/snapshots.h5 --format xyz -o o", "--format: 'xyz' is not a format (one of extxyz, lammps-dump)"},
      {"out/snapshots.h5 -o o", "--format is required"},
      {"out/snapshots.h5 --format extxyz", "--out is required"},
      {"out/snapshots.h5 --format extxyz -o o --frames 6:", "--frames: '6:' selects no frame (the file has 6"},
      {"out/snapshots.h5 --format extxyz -o o --frames 9", "--frames: frame 9 does not exist"},
      {"out/snapshots.h5 --format extxyz -o o --frames a:b", "--frames: 'a' is not a frame index"},
      {"out/snapshots.h5 --format extxyz -o o --frames -1:", "--frames: '-1' is not a frame index"},
      {"missing.h5 --format extxyz -o o", "SNAPSHOTS.h5: cannot read missing.h5"},
      {"spec.json --format extxyz -o o", "SNAPSHOTS.h5: "},
      {"out/snapshots.h5 --format extxyz -o no/such/dir/o", "-o: cannot write no/such/dir/o.tmp"},
  };
  for (const Case& c : cases) {
    const Outcome r = lfdem("export " + c.args);
    EXPECT_NE(r.status, 0) << c.args;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "o")) << c.args;
  }
}

TEST_F(Micro, FitRelaxationRecoversAKnownLawAndRepliesWithTheRouteKeys) {
  // The law of the paper's Fig. 8 with a small deterministic ripple, and a column to ignore.
  std::ostringstream csv;
  csv << "strain,other,eta_r\n";
  for (int i = 0; i <= 60; ++i) {
    const double g = 0.5 * i;
    csv.precision(17);
    csv << g << "," << 1.0 << "," << 12 * std::exp(-0.15 * g) + 13 + 0.01 * std::sin(7.0 * i) << "\n";
  }
  write("series.csv", csv.str());
  const Outcome j = lfdem("fit-relaxation series.csv --column eta_r --json");
  ASSERT_EQ(j.status, 0) << j.err;
  const json r = json::parse(j.out);
  std::vector<std::string> keys;
  for (const auto& [k, v] : r.items()) keys.push_back(k);
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(keys, (std::vector<std::string>{"A", "B", "C", "points", "rss", "std_errors"}));
  EXPECT_EQ(r["std_errors"].size(), 3u);
  EXPECT_NEAR(r["A"].get<double>(), 12, 0.05);
  EXPECT_NEAR(r["B"].get<double>(), 0.15, 0.002);
  EXPECT_NEAR(r["C"].get<double>(), 13, 0.05);
  EXPECT_EQ(r["points"], 61);
  for (const char* p : {"A", "B", "C"}) EXPECT_GT(r["std_errors"][p].get<double>(), 0) << p;
  EXPECT_LT(r["std_errors"]["B"].get<double>(), 0.01);

  // The window keeps the rows with strain in [A, B].
  const Outcome w = lfdem("fit-relaxation series.csv --column eta_r --strain-min 5 --strain-max 20 --json");
  ASSERT_EQ(w.status, 0) << w.err;
  EXPECT_EQ(json::parse(w.out)["points"], 31);
  EXPECT_NEAR(json::parse(w.out)["B"].get<double>(), 0.15, 0.01);

  const Outcome t = lfdem("fit-relaxation series.csv --column eta_r");
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("eta_r = A exp(-B strain) + C  (61 points"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("B = 0.15"), std::string::npos) << t.out;
}

TEST_F(Micro, FitRelaxationErrorsNameTheFlagOrTheLine) {
  write("s.csv", "strain,eta_r\n0,5\n1,4\n2,3.5\n3,x\n4,3.1\n");
  write("nostrain.csv", "gamma,eta_r\n0,1\n");
  struct Case {
    std::string args, says;
  };
  const Case cases[] = {
      {"s.csv --column eta", "--column: s.csv has no column 'eta' (the columns: strain, eta_r)"},
      {"s.csv", "--column is required"},
      {"s.csv --column eta_r", "s.csv:5: column eta_r: 'x' is not a finite number"},
      {"s.csv --column eta_r --strain-max 2", "3 rows in the window --strain-min - --strain-max 2: needs at least 4 points"},
      {"s.csv --column eta_r --strain-min 3 --strain-max 1", "--strain-min: 3 is above --strain-max 1"},
      {"s.csv --column eta_r --strain-min inf", "--strain-min: 'inf' is not a finite number"},
      {"nostrain.csv --column eta_r", "no column strain (the columns: gamma, eta_r)"},
      {"missing.csv --column eta_r", "cannot read missing.csv"},
  };
  for (const Case& c : cases) {
    const Outcome r = lfdem("fit-relaxation " + c.args);
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << "\n" << r.err;
  }
}

TEST_F(Micro, ContactsByPairTypeAddUpAndMatchTheFramesAtTheSameStrain) {
  write("spec.json", dense_spec().dump());
  ASSERT_EQ(lfdem("run spec.json --out out").status, 0);
  auto cols = read_csv(dir_ / "out/timeseries.csv");
  const auto& total = cols["contacts_per_particle"];
  const auto &ss = cols["contacts_per_particle_ss"], &sl = cols["contacts_per_particle_sl"],
             &ll = cols["contacts_per_particle_ll"];
  ASSERT_EQ(ss.size(), total.size());
  ASSERT_EQ(ll.size(), total.size());
  double most = 0;
  for (std::size_t r = 0; r < total.size(); ++r) {
    EXPECT_NEAR(ss[r] + sl[r] + ll[r], total[r], 1e-12) << "row " << r;
    most = std::max(most, std::min({ss[r], sl[r], ll[r]}));
  }
  EXPECT_GT(most, 0) << "the case must have contacts of every pair type in some row";
  // The frames' own count (frame_structure over their contact states) at the same strain.
  auto env = lfdem::store::make_posix_env();
  const std::string out = (dir_ / "out").string();
  auto list = lfdem::store::list_snapshots(*env, out);
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 6u);
  for (const auto& info : *list) {
    auto f = lfdem::store::read_snapshot(*env, out, info.index);
    ASSERT_TRUE(f.ok());
    std::size_t row = 0;
    while (row < cols["strain"].size() && cols["strain"][row] != f->strain) ++row;
    ASSERT_LT(row, cols["strain"].size()) << "no row at the frame's strain " << f->strain;
    const auto c = lfdem::store::frame_structure(*f).contacts;
    EXPECT_EQ(c.ss, ss[row]) << "strain " << f->strain;
    EXPECT_EQ(c.sl, sl[row]) << "strain " << f->strain;
    EXPECT_EQ(c.ll, ll[row]) << "strain " << f->strain;
  }
}

// The snapshots and the checkpoints of one `lfdem worker` job (both through the one run
// driver): each checkpoint's positions are those of the frame at its strain, to the last bit.
TEST_F(Micro, WorkerSnapshotsEqualItsCheckpointsToTheLastBit) {
  json spec = dense_spec();
  spec["output"]["checkpoint_every_strain"] = 0.04;
  fs::create_directories(dir_ / "job");
  write("job/spec.json", spec.dump());
  const Outcome w = lfdem("worker --job-dir job");
  ASSERT_EQ(w.status, 0) << w.err;
  auto env = lfdem::store::make_posix_env();
  const std::string job = (dir_ / "job").string();
  auto list = lfdem::store::list_snapshots(*env, job);
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 6u);
  int compared = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "job")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("ckpt-", 0) != 0 || e.path().extension() != ".h5") continue;
    auto ck = lfdem::store::read_checkpoint(*env, e.path().string());
    ASSERT_TRUE(ck.ok()) << ck.status().to_string();
    bool found = false;
    for (const auto& info : *list) {
      if (info.strain != ck->strain) continue;
      auto f = lfdem::store::read_snapshot(*env, job, info.index);
      ASSERT_TRUE(f.ok());
      ASSERT_EQ(f->position.size(), ck->state.positions.size());
      for (std::size_t k = 0; k < f->position.size(); ++k)
        ASSERT_EQ(std::memcmp(&f->position[k], &ck->state.positions[k], sizeof(double)), 0)
            << name << " coordinate " << k;
      EXPECT_EQ(f->shift, ck->state.lees_edwards_shift) << name;
      found = true;
    }
    EXPECT_TRUE(found) << "no snapshot at the strain of " << name;
    compared += found;
  }
  EXPECT_GE(compared, 2) << "the job must keep checkpoints at two strains or more";
}

}  // namespace
