// End-to-end: the analysis routes of the real lfdemd. GET /v1/jobs/{id}/msd serves the job's
// msd_* columns and the slope over the steady window; POST /v1/analysis/jamming-fit fits the
// paper's Table II data and refuses bad points naming the entry.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "harness.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;

class AnalysisE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    daemon_ = std::make_unique<DaemonProcess>(dir_.file("data"));
    ASSERT_TRUE(daemon_->start()) << daemon_->log();
    http_ = std::make_unique<Http>(daemon_->port());
  }
  std::string run_to_completion(const json& spec) {
    const std::string id = submit(*http_, spec);
    EXPECT_FALSE(id.empty());
    const json job = wait_for_job(*http_, id, is_terminal, std::chrono::seconds(90));
    EXPECT_EQ(job["state"], "completed") << job.dump() << daemon_->log();
    return id;
  }
  TempDir dir_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<Http> http_;
};

TEST_F(AnalysisE2E, MsdServesTheColumnsAndTheSteadySlope) {
  const std::string id = run_to_completion(small_spec(0.2));
  HttpReply r = http_->get("/v1/jobs/" + id + "/msd");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_NE(r.content_type.find("application/json"), std::string::npos);
  const json msd = r.json();
  EXPECT_EQ(msd["id"], id);
  EXPECT_DOUBLE_EQ(msd["discard_strain"].get<double>(), 0.05);

  const json ts = http_->get("/v1/jobs/" + id +
                             "/timeseries?columns=msd_y_small,msd_z_small,msd_y_large,msd_z_large")
                      .json();
  const auto rows = rows_of(ts);
  ASSERT_EQ(rows.size(), 21u);
  ASSERT_EQ(msd["strain"].size(), rows.size());
  const char* species[] = {"small", "small", "large", "large"};
  const char* axes[] = {"y", "z", "y", "z"};
  for (int k = 0; k < 4; ++k) {
    const json& values = msd["species"][species[k]][axes[k]];
    ASSERT_EQ(values.size(), rows.size()) << species[k] << axes[k];
    for (std::size_t i = 0; i < rows.size(); ++i) {
      EXPECT_EQ(msd["strain"][i].get<double>(), rows[i][0]);
      EXPECT_EQ(values[i].get<double>(), rows[i][k + 1]) << species[k] << axes[k] << " row " << i;
    }
    // Rows are equally spaced, so the mean increment over the window [0.05, 0.2] is the
    // end-to-end slope; the MSD grows under shear, and the window has 15 increments, enough
    // for an error.
    const json& s = msd["slopes"][species[k]][axes[k]];
    const std::size_t first = 5, last = rows.size() - 1;
    const double expect = (rows[last][k + 1] - rows[first][k + 1]) / (rows[last][0] - rows[first][0]);
    EXPECT_NEAR(s["slope"].get<double>(), expect, 1e-9 * std::fabs(expect)) << species[k] << axes[k];
    EXPECT_GT(s["slope"].get<double>(), 0);
    EXPECT_GT(s["std_error"].get<double>(), 0);
    EXPECT_NEAR(s["from_strain"].get<double>(), 0.05, 1e-12);
    EXPECT_NEAR(s["to_strain"].get<double>(), 0.2, 1e-12);
  }
}

TEST_F(AnalysisE2E, MsdOfAJobShorterThanTheDiscardHasNoSlopeAndAnUnknownJobIs404) {
  const std::string id = run_to_completion(small_spec(0.03));
  const json msd = http_->get("/v1/jobs/" + id + "/msd").json();
  EXPECT_EQ(msd["strain"].size(), 4u);
  EXPECT_EQ(msd["species"]["large"]["z"].size(), 4u);
  for (const char* sp : {"small", "large"})
    for (const char* ax : {"y", "z"}) {
      EXPECT_TRUE(msd["slopes"][sp][ax]["slope"].is_null()) << sp << ax;
      EXPECT_TRUE(msd["slopes"][sp][ax]["std_error"].is_null()) << sp << ax;
    }
  HttpReply missing = http_->get("/v1/jobs/j-999999/msd");
  EXPECT_EQ(missing.status, 404);
  EXPECT_EQ(missing.content_type, "application/problem+json");
}

TEST_F(AnalysisE2E, JammingFitOfTableII) {
  // Pednekar et al. in the paper's Table II: phi_J = 0.69.
  const json body = {{"points", {{0.60, 70}, {0.62, 120}, {0.64, 220}, {0.65, 320}, {0.66, 560}}}};
  HttpReply r = http_->post_json("/v1/analysis/jamming-fit", body);
  ASSERT_EQ(r.status, 200) << r.body;
  const json fit = r.json();
  EXPECT_NEAR(fit["phi_j"].get<double>(), 0.69, 0.01);
  EXPECT_GT(fit["std_error"].get<double>(), 0);
  EXPECT_LT(fit["std_error"].get<double>(), 0.01);
  ASSERT_EQ(fit["residuals"].size(), 5u);
  EXPECT_EQ(fit["points"], body["points"]);
  EXPECT_TRUE(fit["law"].is_string());
  double rss = 0;
  for (std::size_t i = 0; i < 5; ++i) {
    const double phi = body["points"][i][0], eta = body["points"][i][1];
    const double law = std::pow(1 - phi / fit["phi_j"].get<double>(), -2);
    EXPECT_NEAR(fit["residuals"][i].get<double>(), eta - law, 1e-6 * eta);
    rss += (eta - law) * (eta - law);
  }
  EXPECT_NEAR(fit["rss"].get<double>(), rss, 1e-6 * rss);
}

TEST_F(AnalysisE2E, JammingFitRefusalsNameTheField) {
  struct Case {
    std::string body, field, says;
  };
  const Case cases[] = {
      {R"({"points": [[0.3, 2.8], [0.35, 4.0], [0.4, 6.0], [0.55, 0.5]]})", "points[3][1]", "eta_r"},
      {R"({"points": [[0.3, 2.8], [0, 4.0]]})", "points[1][0]", "phi"},
      {R"({"points": [[0.3, 2.8], [1.2, 4.0]]})", "points[1][0]", "phi"},
      {R"({"points": [[0.3, 2.8], [0.35, "4"]]})", "points[1][1]", "number"},
      {R"({"points": [[0.3, 2.8], [0.35]]})", "points[1]", "pair"},
      {R"({"points": [[0.3, 2.8], 7]})", "points[1]", "pair"},
      {R"({"points": [[0.3, 2.8]]})", "points", "at least 3"},
      {R"({"points": [[0.3, 2.8], [0.35, 4.0]]})", "points", "at least 3"},
      {R"({"points": [[0.5, 10], [0.5, 10], [0.5, 11]]})", "points", "distinct phi"},
      {R"({"points": [[0.3, 2.8, 0.1], [0.35, 4.0, 0], [0.4, 6, 1]]})", "points[1][2]", "eta_r_se"},
      {R"({"points": [[0.3, 2.8, 0.1], [0.35, 4.0], [0.4, 6, 1]]})", "points[1][2]", "eta_r_se"},
      {R"({"points": [[0.3, 2.8], [0.35, 4.0], [0.4, 6]], "weights": "se"})", "points[0][2]",
       "weights none"},
      {R"({"points": [[0.3, 2.8], [0.35, 4.0], [0.4, 6]], "exponent": "free"})", "exponent", "fit"},
      {R"({"points": [[0.3, 2.8], [0.35, 4.0], [0.4, 6]], "prefactor": -1})", "prefactor", "> 0"},
      {R"({"points": [[0.3, 2.8], [0.35, 4.0], [0.4, 6]], "seed": -1})", "seed", "integer"},
      {R"({"points": [[0.3, 2.8], [0.35, 4.0], [0.35, 4.1], [0.45, 11]], "exponent": "fit",
           "prefactor": "fit"})", "points", "4 distinct phi"},
      {R"({"points": {"phi": 0.3}})", "points", "array"},
      {R"({})", "points", "required"},
      {R"({"points": [[0.3, 2.8], [0.35, 4.0], [0.4, 6]], "weights": [1, 1]})", "weights", "se"},
      {R"({"points": [[0.3, 2.8], [0.35, 4.0], [0.4, 6]], "alpha": 2})", "alpha", "unknown"},
      {R"({"sweep": 7, "stress_min": 0.1, "stress_max": 0.3})", "sweep", "sweep"},
      {R"([1, 2])", "points", "points"},
      {R"({"points": )", "points", "JSON"},
  };
  for (const Case& c : cases) {
    HttpReply r = http_->post("/v1/analysis/jamming-fit", c.body);
    EXPECT_EQ(r.status, 400) << c.body << " -> " << r.body;
    EXPECT_EQ(r.content_type, "application/problem+json") << c.body;
    const json p = r.json();
    EXPECT_EQ(p["field"], c.field) << c.body << " -> " << r.body;
    EXPECT_NE(p["detail"].get<std::string>().find(c.says), std::string::npos)
        << c.body << " -> " << r.body;
  }
}

// Triples are weighted by their errors; the reply says so and gives the bootstrap error and
// the residuals in units of the errors. "weights": "none" is the paper's fit of the pairs.
TEST_F(AnalysisE2E, JammingFitWeighsTriplesByTheirErrors) {
  const json pairs = {{0.60, 70}, {0.62, 120}, {0.64, 220}, {0.65, 320}, {0.66, 560}};
  json triples = json::array();
  for (const auto& p : pairs) triples.push_back({p[0], p[1], 0.1 * p[1].get<double>()});
  const json w = http_->post_json("/v1/analysis/jamming-fit", {{"points", triples}}).json();
  ASSERT_TRUE(w.contains("phi_j")) << w.dump();
  EXPECT_EQ(w["weights"], "se");
  EXPECT_EQ(w["points"], triples);
  EXPECT_NEAR(w["phi_j"].get<double>(), 0.69, 0.01);
  EXPECT_GT(w["bootstrap_std_error"].get<double>(), 0);
  EXPECT_GT(w["std_error"].get<double>(), 0);
  EXPECT_EQ(w["dof"], 4);
  double chi2 = 0;
  for (std::size_t i = 0; i < 5; ++i) {
    const double r = w["residuals"][i], n = w["normalized_residuals"][i];
    EXPECT_NEAR(n, r / triples[i][2].get<double>(), 1e-9 * (1 + std::fabs(n)));
    chi2 += n * n;
  }
  EXPECT_NEAR(w["chi2_per_dof"].get<double>(), chi2 / 4, 1e-9 * chi2);
  // The same seed gives the same bootstrap, another seed another.
  json again = w;
  again = http_->post_json("/v1/analysis/jamming-fit", {{"points", triples}}).json();
  EXPECT_EQ(again["bootstrap_std_error"], w["bootstrap_std_error"]);
  const json seeded =
      http_->post_json("/v1/analysis/jamming-fit", {{"points", triples}, {"seed", 9}}).json();
  EXPECT_NE(seeded["bootstrap_std_error"], w["bootstrap_std_error"]);

  const json u = http_->post_json("/v1/analysis/jamming-fit",
                                  {{"points", triples}, {"weights", "none"}}).json();
  const json p = http_->post_json("/v1/analysis/jamming-fit", {{"points", pairs}}).json();
  EXPECT_EQ(u["weights"], "none");
  EXPECT_EQ(p["weights"], "none");
  EXPECT_EQ(u["phi_j"], p["phi_j"]);
  EXPECT_NE(u["phi_j"], w["phi_j"]);
  // A free exponent comes back with its error.
  const json a = http_->post_json("/v1/analysis/jamming-fit",
                                  {{"points", triples}, {"exponent", "fit"}}).json();
  ASSERT_TRUE(a.contains("exponent")) << a.dump();
  EXPECT_GT(a["exponent"]["std_error"].get<double>(), 0);
  EXPECT_EQ(a["dof"], 3);
}

// Points drawn from a known Wyart-Cates law come back as its parameters.
TEST_F(AnalysisE2E, WyartCatesRecoversAKnownLawAndRefusesNamingTheField) {
  const double phi_j0 = 0.64, phi_jmu = 0.58, sigma_star = 2.0, beta = 1.2;
  json pts = json::array();
  for (double phi : {0.46, 0.50, 0.54, 0.56})
    for (double sigma : {0.1, 0.5, 1.0, 2.0, 5.0, 20.0, 100.0}) {
      const double f = std::exp(-std::pow(sigma_star / sigma, beta));
      const double pj = f * phi_jmu + (1 - f) * phi_j0;
      const double eta = std::pow(1 - phi / pj, -2);
      pts.push_back({phi, sigma, eta, 0.02 * eta});
    }
  HttpReply r = http_->post_json("/v1/analysis/wyart-cates", {{"points", pts}});
  ASSERT_EQ(r.status, 200) << r.body;
  const json wc = r.json();
  EXPECT_NEAR(wc["phi_j0"].get<double>(), phi_j0, 1e-5);
  EXPECT_NEAR(wc["phi_jmu"].get<double>(), phi_jmu, 1e-5);
  EXPECT_NEAR(wc["sigma_star"].get<double>(), sigma_star, 1e-3);
  EXPECT_NEAR(wc["beta"].get<double>(), beta, 1e-3);
  for (const char* k : {"phi_j0", "phi_jmu", "sigma_star", "beta"}) {
    EXPECT_GT(wc["std_errors"][k].get<double>(), 0) << k;
    EXPECT_NEAR(wc["correlation"][k][k].get<double>(), 1, 1e-9) << k;
  }
  EXPECT_EQ(wc["weights"], "se");
  EXPECT_EQ(wc["residuals"].size(), pts.size());
  EXPECT_EQ(wc["dof"], static_cast<int>(pts.size()) - 4);

  struct Case {
    json body;
    std::string field, says;
  };
  json bad_sigma = pts;
  bad_sigma[2][1] = 0;
  json few = json::array({pts[0], pts[1], pts[2], pts[3]});
  const Case cases[] = {
      {{{"points", bad_sigma}}, "points[2][1]", "sigma"},
      {{{"points", few}}, "points", "at least 5"},
      {{{"points", pts}, {"weights", "all"}}, "weights", "se"},
      {{{"points", json::array({json::array({0.5, 1})})}}, "points[0]", "eta_r"},
      {{{"points", pts}, {"stress_min", 1}}, "stress_min", "unknown"},
      {{{"sweep", 3}}, "sweep", "sweep id"},
      {{{"sweep", "s-000099"}}, "sweep", ""},
  };
  for (const Case& c : cases) {
    HttpReply b = http_->post_json("/v1/analysis/wyart-cates", c.body);
    EXPECT_EQ(b.status, c.body.contains("sweep") && c.body["sweep"].is_string() ? 404 : 400)
        << c.body.dump() << " -> " << b.body;
    EXPECT_EQ(b.json()["field"], c.field) << b.body;
    EXPECT_NE(b.json()["detail"].get<std::string>().find(c.says), std::string::npos) << b.body;
  }
}

TEST_F(AnalysisE2E, OpenApiListsTheAnalysisRoutes) {
  const json api = http_->get("/v1/openapi.json").json();
  EXPECT_TRUE(api["paths"]["/v1/jobs/{id}/msd"].contains("get"));
  EXPECT_TRUE(api["paths"]["/v1/analysis/jamming-fit"].contains("post"));
  EXPECT_TRUE(api["paths"]["/v1/analysis/wyart-cates"].contains("post"));
}

TEST(AnalysisTokenE2E, JammingFitNeedsTheBearerToken) {
  TempDir dir;
  std::ofstream(dir.file("token")) << "t0ken\n";
  DaemonProcess d(dir.file("data"), {"--token-file", dir.file("token")});
  ASSERT_TRUE(d.start()) << d.log();
  const json body = {{"points", {{0.5, 20}, {0.55, 40}, {0.6, 80}}}};
  EXPECT_EQ(Http(d.port()).post_json("/v1/analysis/jamming-fit", body).status, 401);
  EXPECT_EQ(Http(d.port(), "t0ken").post_json("/v1/analysis/jamming-fit", body).status, 200);
}

}  // namespace
}  // namespace lfdem::testing
