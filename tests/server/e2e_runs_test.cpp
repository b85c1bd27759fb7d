// End-to-end, through a real lfdemd: runs that stop when converged ("until"), their resume
// after kill -9, runs that start from another job's final state ("configuration.from_job"),
// and the 400s for bad values of either, with nothing stored.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "harness.hpp"
#include "lfdem/analysis/stop_rule.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using analysis::StopDecision;

// 30 particles at phi 0.3: eta_r converges to a few per cent within a few strain units, in
// about a second of engine time per strain unit.
json until_spec(double rel_error, double max_strain) {
  return json{{"configuration",
               {{"generate",
                 {{"particles", 30}, {"phi", 0.3}, {"size_ratio", 1.4}, {"large_fraction", 0.5},
                  {"seed", 3}}}}},
              {"control", {{"stress", 1.0}}},
              {"strain", 1.0},
              {"until", {{"rel_error", rel_error}, {"max_strain", max_strain}}},
              {"output", {{"every_strain", 0.1}, {"checkpoint_every_strain", 0.5}}},
              {"analysis", {{"discard_strain", 0.2}}}};
}

// 40 particles at phi 0.5 under sigma/sigma0 = stress: frictional contacts from the start.
json contact_spec(double stress, double strain) {
  return json{{"configuration",
               {{"generate",
                 {{"particles", 40}, {"phi", 0.5}, {"size_ratio", 1.4}, {"large_fraction", 0.5},
                  {"seed", 3}}}}},
              {"control", {{"stress", stress}}},
              {"strain", strain},
              {"output", {{"every_strain", 0.05}, {"checkpoint_every_strain", 0.1}}},
              {"analysis", {{"discard_strain", 0.05}}}};
}

std::size_t column(const std::string& name) {
  const auto names = engine_columns();
  return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
}

analysis::StopRule rule_of(const json& spec) {
  analysis::StopRule r;
  r.strain = spec["strain"].get<double>();
  r.discard_strain = spec["analysis"]["discard_strain"].get<double>();
  if (spec.contains("until"))
    r.until = analysis::Until{spec["until"]["rel_error"].get<double>(),
                              spec["until"]["max_strain"].get<double>()};
  return r;
}

// The rule says `expected` at the last row and continue at every earlier one.
void expect_first_stop(const json& spec, const std::vector<std::vector<double>>& rows,
                       StopDecision expected) {
  const analysis::StopRule rule = rule_of(spec);
  analysis::StopTracker t(rule);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const StopDecision d = t.add(rows[k][0], rows[k][column("eta_r")]);
    if (k + 1 < rows.size())
      ASSERT_EQ(d, StopDecision::kContinue) << "the rule stopped already at strain " << rows[k][0];
    else
      EXPECT_EQ(d, expected) << analysis::stop_decision_name(d) << " at strain " << rows[k][0];
  }
}

std::vector<std::vector<double>> rows_of_job(Http& http, const std::string& id) {
  return rows_of(http.get("/v1/jobs/" + id + "/timeseries").json());
}

// `lfdem run` on the same spec: the uninterrupted run, rows from its CSV.
std::vector<std::vector<double>> cli_rows(const json& spec, const TempDir& dir) {
  const std::string spec_path = dir.file("cli-spec.json");
  std::ofstream(spec_path) << spec.dump();
  std::string out, err;
  EXPECT_EQ(run_capture({LFDEM_PATH, "run", spec_path, "--out", dir.file("cli-out")}, out, err), 0)
      << err;
  std::ifstream in(dir.file("cli-out") + "/timeseries.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) v.push_back(std::stod(cell));
    rows.push_back(v);
  }
  return rows;
}

std::size_t job_count(Http& http) { return http.get("/v1/jobs?limit=1000").json()["jobs"].size(); }

class RunsE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    daemon_ = std::make_unique<DaemonProcess>(dir_.file("data"));
    ASSERT_TRUE(daemon_->start()) << daemon_->log();
    http_ = std::make_unique<Http>(daemon_->port());
  }
  json run_to_end(const json& spec, std::string& id) {
    id = submit(*http_, spec);
    EXPECT_FALSE(id.empty());
    return wait_for_job(*http_, id, is_terminal, std::chrono::seconds(120));
  }
  TempDir dir_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<Http> http_;
};

TEST_F(RunsE2E, UntilStopsConvergedBeforeMaxStrain) {
  const json spec = until_spec(0.06, 20.0);
  const std::string id = submit(*http_, spec);
  ASSERT_FALSE(id.empty());
  json early = http_->get("/v1/jobs/" + id + "/result").json();
  ASSERT_NE(early["state"], "completed") << "the run is seconds long; it cannot be done yet";
  EXPECT_TRUE(early.contains("stopped"));
  EXPECT_TRUE(early["stopped"].is_null()) << early.dump();

  const json job = wait_for_job(*http_, id, is_terminal, std::chrono::seconds(120));
  ASSERT_EQ(job["state"], "completed") << job.dump() << daemon_->log();
  const double reached = job["progress"]["strain"].get<double>();
  EXPECT_GE(reached, 1.0 - 1e-9);
  EXPECT_LT(reached, 20.0);
  EXPECT_DOUBLE_EQ(job["progress"]["target_strain"].get<double>(), 20.0);  // left as planned
  EXPECT_DOUBLE_EQ(job["progress"]["fraction"].get<double>(), 1.0);
  EXPECT_NEAR(job["checkpoints"].back()["strain"].get<double>(), reached, 1e-9);

  const auto rows = rows_of_job(*http_, id);
  ASSERT_FALSE(rows.empty());
  EXPECT_NEAR(rows.back()[0], reached, 1e-9);
  expect_first_stop(spec, rows, StopDecision::kConverged);
  const json res = http_->get("/v1/jobs/" + id + "/result").json();
  EXPECT_EQ(res["stopped"], "converged") << res.dump();
  EXPECT_NE(daemon_->log().find("stopped: converged"), std::string::npos);

  // Its length is the rule's: extend is refused, naming strain, and nothing changes.
  HttpReply ext = http_->post_json("/v1/jobs/" + id + "/extend", json{{"strain", 30}});
  EXPECT_EQ(ext.status, 409) << ext.body;
  EXPECT_EQ(ext.json()["field"], "strain");
  EXPECT_EQ(http_->get("/v1/jobs/" + id).json()["state"], "completed");
}

TEST_F(RunsE2E, UntilHitsMaxStrainAndFixedRunsSayStrain) {
  const json spec = until_spec(0.001, 1.5);
  std::string id;
  const json job = run_to_end(spec, id);
  ASSERT_EQ(job["state"], "completed") << job.dump() << daemon_->log();
  const auto rows = rows_of_job(*http_, id);
  ASSERT_EQ(rows.size(), 16u);
  EXPECT_NEAR(rows.back()[0], 1.5, 1e-12);
  expect_first_stop(spec, rows, StopDecision::kMaxStrain);
  EXPECT_EQ(http_->get("/v1/jobs/" + id + "/result").json()["stopped"], "max_strain");

  std::string fixed;
  ASSERT_EQ(run_to_end(contact_spec(1.0, 0.1), fixed)["state"], "completed");
  EXPECT_EQ(http_->get("/v1/jobs/" + fixed + "/result").json()["stopped"], "strain");
}

TEST_F(RunsE2E, FromJobStartsWhereItsParentEnded) {
  std::string parent;
  ASSERT_EQ(run_to_end(contact_spec(1.0, 0.2), parent)["state"], "completed") << daemon_->log();
  const auto parent_rows = rows_of_job(*http_, parent);
  const std::vector<double>& last = parent_rows.back();
  ASSERT_GT(last[column("frictional_contacts_per_particle")], 0) << "no contacts to carry over";

  // Same control: the child's strain-0 row is the parent's last row, counters at zero.
  json same = contact_spec(1.0, 0.1);
  same["configuration"] = {{"from_job", parent}};
  std::string child;
  const json job = run_to_end(same, child);
  ASSERT_EQ(job["state"], "completed") << job.dump() << daemon_->log();
  EXPECT_EQ(job["spec"]["configuration"], json({{"from_job", parent}, {"from_strain", 0.2}}));
  EXPECT_NE(daemon_->log().find("starting from " + parent + "'s ckpt-"), std::string::npos);
  const auto rows = rows_of_job(*http_, child);
  ASSERT_EQ(rows.size(), 3u);
  const std::vector<double>& first = rows.front();
  for (const char* zero : {"strain", "time", "steps", "msd_y_small", "msd_z_small", "msd_y_large",
                           "msd_z_large"})
    EXPECT_EQ(first[column(zero)], 0.0) << zero;
  for (const char* carried : {"contacts_per_particle", "frictional_contacts_per_particle",
                              "sliding_contacts_per_particle", "min_gap", "pairs",
                              "max_tangential_stretch", "eta_r", "N1", "N2", "pressure",
                              "shear_rate"}) {
    const double a = first[column(carried)], b = last[column(carried)];
    EXPECT_LE(std::fabs(a - b), 1e-9 * std::max(1.0, std::fabs(b))) << carried << ": " << a << " vs " << b;
  }
  EXPECT_NEAR(rows.back()[0], 0.1, 1e-12);

  // A stress ramp: the grandchild at sigma/sigma0 = 10 starts from the child's end; the state
  // carries over, the rate answers the new stress.
  json ramp = contact_spec(10.0, 0.1);
  ramp["configuration"] = {{"from_job", child}};
  std::string grandchild;
  ASSERT_EQ(run_to_end(ramp, grandchild)["state"], "completed") << daemon_->log();
  const auto ramp_rows = rows_of_job(*http_, grandchild);
  for (const char* carried : {"contacts_per_particle", "min_gap", "pairs"})
    EXPECT_DOUBLE_EQ(ramp_rows.front()[column(carried)], rows.back()[column(carried)]) << carried;
  EXPECT_NEAR(ramp_rows.front()[column("shear_stress")], 10.0, 1e-9);
  EXPECT_GT(ramp_rows.front()[column("shear_rate")], 2 * rows.back()[column("shear_rate")]);

  // The parent is untouched.
  EXPECT_EQ(max_relative_difference(rows_of_job(*http_, parent), parent_rows), 0.0);
}

TEST_F(RunsE2E, BadUntilAndFromJobAre400sWithNothingStored) {
  std::string done;
  ASSERT_EQ(run_to_end(contact_spec(1.0, 0.1), done)["state"], "completed");
  // A long job keeps the single worker busy: it is running, the next one queued.
  const std::string running = submit(*http_, contact_spec(1.0, 50.0));
  ASSERT_EQ(wait_for_job(*http_, running, [](const json& j) { return j["state"] == "running"; },
                         std::chrono::seconds(30))["state"],
            "running");
  const std::string queued = submit(*http_, contact_spec(1.0, 0.1));
  ASSERT_EQ(http_->get("/v1/jobs/" + queued).json()["state"], "queued");
  const std::size_t before = job_count(*http_);

  struct Case {
    std::string field, says;
    json configuration;  // null: keep the generated one
    json until;          // null: none
  };
  const Case cases[] = {
      {"configuration.from_job", "j-999999, which does not exist", {{"from_job", "j-999999"}}, nullptr},
      {"configuration.from_job", running + ", which is running, not completed", {{"from_job", running}}, nullptr},
      {"configuration.from_job", queued + ", which is queued, not completed", {{"from_job", queued}}, nullptr},
      {"configuration.from_job", "job id", {{"from_job", "../j-000001"}}, nullptr},
      {"configuration.from_strain", "no checkpoint at strain 0.05", {{"from_job", done}, {"from_strain", 0.05}}, nullptr},
      {"until.rel_error", "(0, 1)", nullptr, {{"rel_error", 1.5}, {"max_strain", 10}}},
      {"until.max_strain", ">= strain", nullptr, {{"rel_error", 0.02}, {"max_strain", 0.05}}},
      {"until.max_strain", "is required", nullptr, {{"rel_error", 0.02}}},
  };
  for (const Case& c : cases) {
    json spec = contact_spec(1.0, 0.1);
    if (!c.configuration.is_null()) spec["configuration"] = c.configuration;
    if (!c.until.is_null()) spec["until"] = c.until;
    HttpReply r = http_->post_json("/v1/jobs", spec);
    EXPECT_EQ(r.status, 400) << c.field << ": " << r.body;
    const json p = r.json();
    EXPECT_EQ(p["field"], c.field) << r.body;
    EXPECT_NE(p["detail"].get<std::string>().find(c.says), std::string::npos) << r.body;
  }

  // A completed parent whose final checkpoint no longer validates.
  const json done_job = http_->get("/v1/jobs/" + done).json();
  const std::string final_file = done_job["checkpoints"].back()["file"];
  const fs::path ckpt = fs::path(dir_.file("data")) / "jobs" / done / final_file;
  fs::resize_file(ckpt, fs::file_size(ckpt) / 2);
  json spec = contact_spec(1.0, 0.1);
  spec["configuration"] = {{"from_job", done}};
  HttpReply r = http_->post_json("/v1/jobs", spec);
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_EQ(r.json()["field"], "configuration.from_job");
  EXPECT_NE(r.json()["detail"].get<std::string>().find("checkpoint " + final_file + " does not validate"),
            std::string::npos)
      << r.body;

  EXPECT_EQ(job_count(*http_), before) << "a refused submission stored a job";
  http_->post("/v1/jobs/" + running + "/cancel", "");
  http_->post("/v1/jobs/" + queued + "/cancel", "");
}

TEST(RunsCrashE2E, UntilResumedAfterKillNineStopsAtTheSameRow) {
  TempDir dir;
  const json spec = until_spec(0.06, 20.0);
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  std::string id;
  {
    Http http(d.port());
    id = submit(http, spec);
    ASSERT_FALSE(id.empty());
    const json job = wait_for_job(
        http, id, [](const json& j) { return !j["checkpoints"].empty() || is_terminal(j); },
        std::chrono::seconds(60), std::chrono::milliseconds(5));
    ASSERT_EQ(job["state"], "running") << job.dump();
    d.kill9();
  }
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const json job = wait_for_job(http, id, is_terminal, std::chrono::seconds(120));
  ASSERT_EQ(job["state"], "completed") << job.dump() << d.log();
  EXPECT_EQ(job["attempts"], 2);
  EXPECT_NE(d.log().find("resumed from ckpt-"), std::string::npos) << d.log();

  const auto rows = rows_of_job(http, id);
  const auto uninterrupted = cli_rows(spec, dir);
  ASSERT_EQ(rows.size(), uninterrupted.size())
      << "stopped at strain " << rows.back()[0] << ", uninterrupted at " << uninterrupted.back()[0];
  EXPECT_EQ(max_relative_difference(rows, uninterrupted), 0.0);
  expect_first_stop(spec, rows, StopDecision::kConverged);
  EXPECT_EQ(http.get("/v1/jobs/" + id + "/result").json()["stopped"], "converged");
}

}  // namespace
}  // namespace lfdem::testing
