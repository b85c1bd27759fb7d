// End-to-end: the microstructure routes of the real lfdemd on a real run with snapshots.
// GET /v1/jobs/{id}/snapshots lists the frames; /snapshots/{k} serves each as JSON, extended
// XYZ and a LAMMPS dump, and Debian's python3-ase (a reader lfdem did not write) reads the
// text forms back to the JSON's positions, cell and radii; /structure's psi, layer spacing
// and contacts by pair type are recomputed here from the JSON frames by their definitions;
// POST /v1/analysis/relaxation-fit on a job's column is the fit of that column's rows. A
// running job serves the frames written so far, and bad requests name the parameter.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <fstream>

#include "harness.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

constexpr double kEvery = 0.05;  // output.snapshot_every_strain of these runs

json snapshot_spec(double strain) {
  json s = small_spec(strain, 0.1);
  s["output"]["snapshot_every_strain"] = kEvery;
  s["analysis"]["discard_strain"] = 0.1;
  return s;
}

class StructureE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    daemon_ = std::make_unique<DaemonProcess>(dir_.file("data"));
    ASSERT_TRUE(daemon_->start()) << daemon_->log();
    http_ = std::make_unique<Http>(daemon_->port());
  }
  std::string run_to_completion(const json& spec) {
    const std::string id = submit(*http_, spec);
    EXPECT_FALSE(id.empty());
    const json job = wait_for_job(*http_, id, is_terminal, 120s);
    EXPECT_EQ(job["state"], "completed") << job.dump() << daemon_->log();
    return id;
  }
  json get_json(const std::string& path) {
    HttpReply r = http_->get(path);
    EXPECT_EQ(r.status, 200) << path << ": " << r.body;
    EXPECT_NE(r.content_type.find("application/json"), std::string::npos) << path;
    return r.json();
  }
  // The problem a request got: its status and field.
  std::pair<int, std::string> problem(const HttpReply& r) {
    const json p = r.json();
    return {r.status, p.is_object() && p.contains("field") ? p["field"].get<std::string>() : ""};
  }
  TempDir dir_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<Http> http_;
};

// ASE's reading of a file of frames (read_frames_ase.py).
json read_with_ase(const std::string& file, const std::string& format) {
  std::string out, err;
  const int rc = run_capture({"/usr/bin/python3", LFDEM_READ_FRAMES_ASE, file, format}, out, err);
  EXPECT_EQ(rc, 0) << err;
  return json::parse(out, nullptr, false);
}

// psi of one species by the definition, written again here: the maximum over
// m = 1 .. floor(Lz / a) of |(1/N) sum exp(2 pi i m z / Lz)|, and Lz / m at the first maximum.
std::pair<double, double> psi_by_definition(const std::vector<double>& z, double Lz, double a) {
  const int modes = std::max(1, static_cast<int>(std::floor(Lz / a)));
  double best = -1, spacing = 0;
  for (int m = 1; m <= modes; ++m) {
    std::complex<double> sum = 0;
    for (double zj : z) sum += std::polar(1.0, 2 * M_PI * m * zj / Lz);
    const double amp = std::abs(sum) / static_cast<double>(z.size());
    if (amp > best + 1e-12) best = amp, spacing = Lz / m;
  }
  return {best, spacing};
}

TEST_F(StructureE2E, EveryFrameInEachFormatReadsBackWithAse) {
  const std::string id = run_to_completion(snapshot_spec(0.3));
  const json list = get_json("/v1/jobs/" + id + "/snapshots");
  EXPECT_EQ(list["id"], id);
  const json& frames = list["snapshots"];
  ASSERT_EQ(frames.size(), 7u) << list.dump();  // strain 0, 0.05, ..., 0.3
  std::ofstream xyz(dir_.file("all.xyz")), dump(dir_.file("all.dump"));
  std::vector<json> parsed;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k]["index"], k);
    EXPECT_NEAR(frames[k]["strain"].get<double>(), kEvery * k, 1e-12);
    const std::string base = "/v1/jobs/" + id + "/snapshots/" + std::to_string(k);
    const json f = get_json(base + "?format=json");
    EXPECT_EQ(f, get_json(base)) << "json is the default";
    EXPECT_EQ(f["index"], k);
    EXPECT_EQ(f["strain"], frames[k]["strain"]);
    ASSERT_EQ(f["particles"]["position"].size(), 60u);
    ASSERT_EQ(f["particles"]["radius"].size(), 60u);
    EXPECT_EQ(f["units"]["position"], "a_s");
    for (const char* format : {"extxyz", "lammps-dump"}) {
      HttpReply r = http_->get(base + "?format=" + format);
      ASSERT_EQ(r.status, 200) << r.body;
      EXPECT_NE(r.content_type.find("text/plain"), std::string::npos) << format;
      (std::string(format) == "extxyz" ? xyz : dump) << r.body;
    }
    parsed.push_back(f);
  }
  xyz.close();
  dump.close();
  const json ext = read_with_ase(dir_.file("all.xyz"), "extxyz");
  const json lmp = read_with_ase(dir_.file("all.dump"), "lammps-dump-text");
  ASSERT_EQ(ext["frames"].size(), frames.size()) << ext.dump().substr(0, 400);
  ASSERT_EQ(lmp["frames"].size(), frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const json& f = parsed[k];
    const double Lx = f["box"]["Lx"], Ly = f["box"]["Ly"], Lz = f["box"]["Lz"];
    const double shift = f["box"]["shift"];
    for (const json* a : {&ext["frames"][k], &lmp["frames"][k]}) {
      const json& cell = (*a)["cell"];
      EXPECT_NEAR(cell[0][0].get<double>(), Lx, 1e-12);
      EXPECT_NEAR(cell[1][1].get<double>(), Ly, 1e-12);
      EXPECT_NEAR(cell[2][2].get<double>(), Lz, 1e-12);
      EXPECT_EQ(cell[0][1].get<double>(), 0.0);
      EXPECT_EQ(cell[1][0].get<double>(), 0.0);
      // The gradient vector leans by the Lees-Edwards shift (taken into (-Lx/2, Lx/2]).
      const double tilt = cell[2][0].get<double>();
      EXPECT_LE(std::fabs(tilt), Lx / 2 + 1e-12);
      const double turns = (shift - tilt) / Lx;
      EXPECT_NEAR(turns, std::round(turns), 1e-9) << "frame " << k;
      EXPECT_EQ((*a)["pbc"], json::array({true, true, true}));
      for (std::size_t i = 0; i < 60; ++i)
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR((*a)["positions"][i][c].get<double>(),
                      f["particles"]["position"][i][c].get<double>(), 1e-12)
              << "frame " << k << " particle " << i;
    }
    for (std::size_t i = 0; i < 60; ++i)
      EXPECT_EQ(ext["frames"][k]["radius"][i].get<double>(),
                f["particles"]["radius"][i].get<double>());
  }
}

TEST_F(StructureE2E, StructureMeasuresAreThoseOfTheFrames) {
  const std::string id = run_to_completion(snapshot_spec(0.3));
  const json doc = get_json("/v1/jobs/" + id + "/structure");
  EXPECT_EQ(doc["id"], id);
  EXPECT_DOUBLE_EQ(doc["discard_strain"].get<double>(), 0.1);
  const json& frames = doc["frames"];
  ASSERT_EQ(frames.size(), 7u);
  double total_contacts = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const json& s = frames[k];
    EXPECT_EQ(s["index"], k);
    const json f = get_json("/v1/jobs/" + id + "/snapshots/" + std::to_string(k));
    EXPECT_EQ(s["strain"], f["strain"]);
    const auto& p = f["particles"];
    std::vector<double> z[2];
    double radius[2] = {0, 0};
    std::vector<int> large;
    for (std::size_t i = 0; i < p["radius"].size(); ++i) {
      const int sp = p["species"][i].get<int>();
      large.push_back(sp);
      z[sp].push_back(p["position"][i][2].get<double>());
      radius[sp] = p["radius"][i].get<double>();
    }
    EXPECT_EQ(radius[0], 1.0);
    EXPECT_EQ(radius[1], 1.4);
    const double Lz = f["box"]["Lz"];
    const char* names[] = {"small", "large"};
    for (int sp = 0; sp < 2; ++sp) {
      const auto [psi, spacing] = psi_by_definition(z[sp], Lz, radius[sp]);
      EXPECT_NEAR(s["psi"][names[sp]].get<double>(), psi, 1e-9) << names[sp] << " frame " << k;
      EXPECT_NEAR(s["layer_spacing"][names[sp]].get<double>(), spacing, 1e-9) << names[sp];
      EXPECT_EQ(s["count"][names[sp]], z[sp].size());
      EXPECT_GT(s["psi_baseline"][names[sp]].get<double>(), 0.0);
      EXPECT_LT(s["psi_baseline"][names[sp]].get<double>(), 1.0);
    }
    // Fewer large particles (16 of 60): a higher random baseline.
    EXPECT_GT(s["psi_baseline"]["large"].get<double>(), s["psi_baseline"]["small"].get<double>());
    // Contacts per particle by pair type, 2 N_type / N, counted here from the frame's pairs.
    double n[3] = {0, 0, 0};
    const auto& q = f["pairs"];
    for (std::size_t m = 0; m < q["i"].size(); ++m)
      if (q["contact_state"][m].get<int>() != 0)
        n[large[q["i"][m].get<int>()] + large[q["j"][m].get<int>()]] += 1;
    const double N = static_cast<double>(large.size());
    EXPECT_NEAR(s["contacts_per_particle"]["ss"].get<double>(), 2 * n[0] / N, 1e-12);
    EXPECT_NEAR(s["contacts_per_particle"]["sl"].get<double>(), 2 * n[1] / N, 1e-12);
    EXPECT_NEAR(s["contacts_per_particle"]["ll"].get<double>(), 2 * n[2] / N, 1e-12);
    total_contacts += n[0] + n[1] + n[2];
  }
  EXPECT_GT(total_contacts, 0) << "a sheared suspension at phi 0.5 makes some contacts";

  // g(r) over the frames at strain >= 0.1: 0.1, 0.15, ..., 0.3.
  const json& g = doc["g_r"];
  EXPECT_NEAR(g["strain_min"].get<double>(), 0.1, 1e-12);
  EXPECT_EQ(g["frames"], 5);
  const std::size_t bins = g["r"].size();
  ASSERT_GT(bins, 40u);
  for (const char* t : {"ss", "sl", "ll"}) ASSERT_EQ(g[t].size(), bins) << t;
  // No two centres closer than the contact distance less a small overlap (ss 2, sl 2.4, ll
  // 2.8); far away the partial g's average to about 1.
  const double contact[3] = {2.0, 2.4, 2.8};
  const char* types[] = {"ss", "sl", "ll"};
  for (int t = 0; t < 3; ++t) {
    double far = 0;
    int far_bins = 0;
    for (std::size_t b = 0; b < bins; ++b) {
      const double r = g["r"][b];
      const double v = g[types[t]][b];
      EXPECT_GE(v, 0.0);
      if (r < 0.8 * contact[t]) EXPECT_EQ(v, 0.0) << types[t] << " at r = " << r;
      if (r > 3.2) far += v, ++far_bins;
    }
    ASSERT_GT(far_bins, 0);
    EXPECT_NEAR(far / far_bins, 1.0, 0.25) << types[t];
  }
}

TEST_F(StructureE2E, RelaxationFitOfAJobColumnIsTheFitOfItsRows) {
  const std::string id = run_to_completion(snapshot_spec(0.3));
  const auto rows = rows_of(get_json("/v1/jobs/" + id + "/timeseries?columns=pressure"));
  json points = json::array();
  for (const auto& r : rows)
    if (r[0] >= 0.05 && r[0] <= 0.25) points.push_back({r[0], r[1]});
  ASSERT_EQ(points.size(), 21u);
  HttpReply inline_fit = http_->post_json("/v1/analysis/relaxation-fit", {{"points", points}});
  ASSERT_EQ(inline_fit.status, 200) << inline_fit.body;
  HttpReply job_fit = http_->post_json(
      "/v1/analysis/relaxation-fit",
      {{"job", id}, {"column", "pressure"}, {"strain_min", 0.05}, {"strain_max", 0.25}});
  ASSERT_EQ(job_fit.status, 200) << job_fit.body;
  const json a = inline_fit.json(), b = job_fit.json();
  for (const char* k : {"A", "B", "C", "rss", "points", "std_errors"}) EXPECT_EQ(a[k], b[k]) << k;
  EXPECT_EQ(b["points"], 21);
  // The default column is eta_r, over all rows.
  const json eta = http_->post_json("/v1/analysis/relaxation-fit", {{"job", id}}).json();
  EXPECT_EQ(eta["points"], rows.size()) << eta.dump();

  // The law itself, sampled: the fit gives back the paper's Fig. 8 numbers.
  json law = json::array();
  for (int i = 0; i <= 60; ++i) law.push_back({0.5 * i, 12 * std::exp(-0.15 * 0.5 * i) + 13});
  const json exact = http_->post_json("/v1/analysis/relaxation-fit", {{"points", law}}).json();
  EXPECT_NEAR(exact["A"].get<double>(), 12, 1e-6) << exact.dump();
  EXPECT_NEAR(exact["B"].get<double>(), 0.15, 1e-7);
  EXPECT_NEAR(exact["C"].get<double>(), 13, 1e-6);
  EXPECT_LT(exact["rss"].get<double>(), 1e-12);
  EXPECT_EQ(exact["bounded"], true);
  for (const char* k : {"A", "B", "C"}) EXPECT_TRUE(exact["std_errors"].contains(k));

  const std::string route = "/v1/analysis/relaxation-fit";
  EXPECT_EQ(problem(http_->post_json(route, {{"job", id}, {"column", "nope"}})),
            (std::pair<int, std::string>{400, "column"}));
  EXPECT_EQ(problem(http_->post_json(route, {{"job", "j-999999"}})),
            (std::pair<int, std::string>{404, "job"}));
  EXPECT_EQ(problem(http_->post_json(route, {{"job", id}, {"points", law}})).first, 400);
  EXPECT_EQ(problem(http_->post_json(route, {{"job", id}, {"colum", "eta_r"}})),
            (std::pair<int, std::string>{400, "colum"}));
  EXPECT_EQ(problem(http_->post_json(route, {{"job", id}, {"strain_min", "0.1"}})),
            (std::pair<int, std::string>{400, "strain_min"}));
  EXPECT_EQ(problem(http_->post_json(route, {{"job", id}, {"strain_min", 0.2}, {"strain_max", 0.1}})),
            (std::pair<int, std::string>{400, "strain_min"}));
  EXPECT_EQ(problem(http_->post_json(route, {{"job", id}, {"strain_min", 0.29}})),
            (std::pair<int, std::string>{400, "strain_min"}))
      << "two rows in the window";
  json bad = law;
  bad[2] = {1.0, "x"};
  EXPECT_EQ(problem(http_->post_json(route, {{"points", bad}})),
            (std::pair<int, std::string>{400, "points[2]"}));
  EXPECT_EQ(http_->post(route, "{not json").status, 400);
  EXPECT_EQ(problem(http_->post_json(route, json::array())).first, 400);
}

TEST_F(StructureE2E, ARunningJobServesTheFramesWrittenSoFar) {
  const std::string id = submit(*http_, snapshot_spec(4.0));
  ASSERT_FALSE(id.empty());
  const json job = wait_for_job(
      *http_, id,
      [](const json& j) { return is_terminal(j) || j["progress"]["strain"].get<double>() > 0.16; },
      90s);
  ASSERT_EQ(job["state"], "running") << job.dump();
  const json list = get_json("/v1/jobs/" + id + "/snapshots");
  const std::size_t n = list["snapshots"].size();
  ASSERT_GE(n, 4u) << list.dump();
  for (std::size_t k = 0; k < n; ++k) EXPECT_NEAR(list["snapshots"][k]["strain"].get<double>(), kEvery * k, 1e-12);
  const json doc = get_json("/v1/jobs/" + id + "/structure");
  EXPECT_GE(doc["frames"].size(), n);  // the run goes on between the two requests
  for (const char* format : {"json", "extxyz", "lammps-dump"})
    EXPECT_EQ(http_->get("/v1/jobs/" + id + "/snapshots/" + std::to_string(n - 1) + "?format=" + format).status, 200)
        << format;
  EXPECT_EQ(http_->get("/v1/jobs/" + id).json()["state"], "running");
  http_->post("/v1/jobs/" + id + "/cancel", "");
}

TEST_F(StructureE2E, BadFrameRequestsNameTheParameter) {
  const std::string id = run_to_completion(snapshot_spec(0.1));
  const std::string base = "/v1/jobs/" + id + "/snapshots/";
  for (const char* k : {"abc", "-1", "1.5", "9999999999999999999", "%20"})
    EXPECT_EQ(problem(http_->get(base + k)), (std::pair<int, std::string>{400, "k"})) << k;
  EXPECT_EQ(problem(http_->get(base + "3")), (std::pair<int, std::string>{404, "k"}));
  EXPECT_EQ(problem(http_->get(base + "0?format=xyz")), (std::pair<int, std::string>{400, "format"}));
  EXPECT_EQ(problem(http_->get(base + "0?format=")), (std::pair<int, std::string>{400, "format"}));
  for (const char* route : {"/snapshots", "/snapshots/0", "/structure"})
    EXPECT_EQ(http_->get(std::string("/v1/jobs/j-999999") + route).status, 404) << route;

  // A run without snapshots: nothing to list, no frame, an empty structure.
  json off = snapshot_spec(0.05);
  off["output"]["snapshot_every_strain"] = 0;
  const std::string none = run_to_completion(off);
  EXPECT_EQ(get_json("/v1/jobs/" + none + "/snapshots")["snapshots"], json::array());
  EXPECT_EQ(problem(http_->get("/v1/jobs/" + none + "/snapshots/0")), (std::pair<int, std::string>{404, "k"}));
  const json empty = get_json("/v1/jobs/" + none + "/structure");
  EXPECT_EQ(empty["frames"], json::array());
  EXPECT_TRUE(empty["g_r"]["r"].is_null());
  EXPECT_TRUE(empty["g_r"]["strain_min"].is_null());
}

}  // namespace
}  // namespace lfdem::testing
