// Snapshots, structure measures and the relaxation fit (see structure_service.hpp).
#include "lfdem/server/structure_service.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "lfdem/analysis/relaxation_fit.hpp"
#include "lfdem/analysis/structure.hpp"
#include "lfdem/server/json_number.hpp"
#include "lfdem/store/frame_export.hpp"
#include "lfdem/store/frame_structure.hpp"
#include "lfdem/store/layout.hpp"
#include "lfdem/store/snapshot_file.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

// g(r) bins: fine enough to resolve the contact peak, out to half the box or 10 a_s.
constexpr double kGrBin = 0.05;
constexpr double kGrMax = 10.0;

Outcome<std::string> job_dir_of(const JobService& service, const std::string& id) {
  auto job = service.get(id);
  if (!job.ok()) return job.problem();
  return store::job_dir(service.data_dir(), id);
}

template <class V>
json columns(const V& v, int width) {
  json out = json::array();
  for (std::size_t k = 0; k + width <= v.size(); k += width) {
    if (width == 1) {
      out.push_back(v[k]);
    } else {
      json row = json::array();
      for (int c = 0; c < width; ++c) row.push_back(v[k + c]);
      out.push_back(std::move(row));
    }
  }
  return out;
}

}  // namespace

Outcome<json> snapshot_list(const JobService& service, const std::string& id) {
  auto dir = job_dir_of(service, id);
  if (!dir.ok()) return dir.problem();
  auto list = store::list_snapshots(*service.env(), dir.value());
  if (!list.ok()) return problem_from(list.status());
  json items = json::array();
  for (const auto& s : *list) items.push_back({{"index", s.index}, {"strain", s.strain}});
  return json{{"id", id}, {"snapshots", std::move(items)}};
}

json frame_json(const Frame& f, std::uint64_t index) {
  json particles = json::object(), pairs = json::object(), units = json::object();
  for (const auto& fd : frame_particle_fields()) {
    particles[fd.name] = columns(f.*fd.member, fd.width);
    units[fd.name] = fd.unit;
  }
  for (const auto& fd : frame_particle_int_fields()) particles[fd.name] = columns(f.*fd.member, 1);
  for (const auto& fd : frame_pair_fields()) {
    pairs[fd.name] = columns(f.*fd.member, fd.width);
    units[fd.name] = fd.unit;
  }
  pairs["i"] = columns(f.pair_i, 1);
  pairs["j"] = columns(f.pair_j, 1);
  pairs["contact_state"] = columns(f.contact_state, 1);
  return json{{"index", index},
              {"strain", f.strain},
              {"time", f.time},
              {"shear_rate", f.shear_rate},
              {"box", {{"Lx", f.Lx}, {"Ly", f.Ly}, {"Lz", f.Lz}, {"shift", f.shift}}},
              {"particles", std::move(particles)},
              {"pairs", std::move(pairs)},
              {"units", std::move(units)}};
}

Outcome<SnapshotReply> snapshot_reply(const JobService& service, const std::string& id,
                                      const std::string& k, const std::string& format) {
  auto dir = job_dir_of(service, id);
  if (!dir.ok()) return dir.problem();
  if (k.empty() || k.size() > 12 || k.find_first_not_of("0123456789") != std::string::npos)
    return Problem::bad_request("k must be a frame index (0, 1, ...) from GET /v1/jobs/" + id +
                                    "/snapshots",
                                "k");
  const std::uint64_t index = std::stoull(k);
  std::optional<store::ExportFormat> text_format;
  if (format != "json") {
    text_format = store::parse_export_format(format);
    if (!text_format)
      return Problem::bad_request(
          std::string("format must be one of json, ") + store::export_format_names(), "format");
  }
  auto frame = store::read_snapshot(*service.env(), dir.value(), index);
  if (!frame.ok()) {
    Problem p = problem_from(frame.status());
    if (p.status == 404) p.field = "k";  // the job exists: the frame does not
    return p;
  }
  if (!text_format) return SnapshotReply{reply_text(frame_json(*frame, index)), "application/json"};
  return SnapshotReply{store::export_frame(*frame, *text_format, index), "text/plain; charset=utf-8"};
}

Outcome<json> structure_document(const JobService& service, const std::string& id) {
  auto dir = job_dir_of(service, id);
  if (!dir.ok()) return dir.problem();
  auto discard_or = service.discard_strain(id);
  if (!discard_or.ok()) return discard_or.problem();
  const double discard = discard_or.value();
  json frames = json::array();
  std::optional<analysis::PairDistribution> gr;
  double strain_min = std::numeric_limits<double>::quiet_NaN();
  const store::Status read = store::read_snapshots(
      *service.env(), dir.value(), [&](const store::SnapshotInfo& info, const Frame& f) {
        const store::FrameStructure s = store::frame_structure(f);
        frames.push_back(
            {{"index", info.index},
             {"strain", f.strain},
             {"psi", {{"small", s.small.psi}, {"large", s.large.psi}}},
             {"layer_spacing", {{"small", s.small.spacing}, {"large", s.large.spacing}}},
             {"psi_baseline",
              {{"small", s.small.random_baseline}, {"large", s.large.random_baseline}}},
             {"count", {{"small", s.small.count}, {"large", s.large.count}}},
             {"contacts_per_particle",
              {{"ss", s.contacts.ss}, {"sl", s.contacts.sl}, {"ll", s.contacts.ll}}}});
        if (f.strain + 1e-12 < discard) return store::Status::ok_status();
        if (!gr) {
          gr.emplace(std::min({kGrMax, 0.5 * f.Lx, 0.5 * f.Ly, 0.5 * f.Lz}), kGrBin);
          strain_min = f.strain;
        }
        store::add_to_pair_distribution(*gr, f);
        return store::Status::ok_status();
      });
  if (!read.ok()) return problem_from(read);
  json g_r{{"r", nullptr}, {"ss", nullptr}, {"sl", nullptr}, {"ll", nullptr},
           {"strain_min", finite_or_null(strain_min)}, {"frames", gr ? gr->frames() : 0}};
  if (gr) {
    g_r["r"] = gr->r();
    g_r["ss"] = gr->g(0);
    g_r["sl"] = gr->g(1);
    g_r["ll"] = gr->g(2);
  }
  return json{{"id", id}, {"discard_strain", discard}, {"frames", std::move(frames)},
              {"g_r", std::move(g_r)}};
}

namespace {

// The [[strain, value], ...] of the inline form.
Outcome<bool> read_points(const json& pts, std::vector<double>& strain, std::vector<double>& value) {
  if (!pts.is_array()) return Problem::bad_request("points must be an array of [strain, value] pairs", "points");
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const std::string where = "points[" + std::to_string(i) + "]";
    if (!pts[i].is_array() || pts[i].size() != 2 || !pts[i][0].is_number() || !pts[i][1].is_number())
      return Problem::bad_request(where + " must be a [strain, value] pair of numbers", where);
    strain.push_back(pts[i][0].get<double>());
    value.push_back(pts[i][1].get<double>());
  }
  return true;
}

// The rows of the job form: `column` against strain within [strain_min, strain_max]. Rows
// whose value is not finite (a column undefined at strain 0) are left out, not refused: they
// are the job's, not the caller's.
Outcome<bool> read_job_column(const JobService& service, const json& body, std::vector<double>& strain,
                              std::vector<double>& value) {
  if (!body["job"].is_string()) return Problem::bad_request("job must be a job id", "job");
  const std::string id = body["job"].get<std::string>();
  std::string column = "eta_r";
  if (body.contains("column")) {
    if (!body["column"].is_string() || body["column"].get<std::string>().empty())
      return Problem::bad_request("column must be a time-series column name", "column");
    column = body["column"].get<std::string>();
    if (column == "strain") return Problem::bad_request("column must be a column other than strain", "column");
  }
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  for (auto [key, target] : {std::pair<const char*, double*>{"strain_min", &lo}, {"strain_max", &hi}}) {
    if (!body.contains(key) || body[key].is_null()) continue;
    if (!body[key].is_number() || !std::isfinite(body[key].get<double>()))
      return Problem::bad_request(std::string(key) + " must be a finite number", key);
    *target = body[key].get<double>();
  }
  if (!(lo <= hi)) return Problem::bad_request("strain_min must not exceed strain_max", "strain_min");
  auto table = service.timeseries(id, column, "");
  if (!table.ok()) {
    Problem p = table.problem();
    if (p.status == 400) p.field = "column";
    if (p.status == 404) p.field = "job";
    return p;
  }
  for (const auto& row : table.value().rows) {
    if (row.size() < 2 || !(row[0] >= lo && row[0] <= hi) || !std::isfinite(row[1])) continue;
    strain.push_back(row[0]);
    value.push_back(row[1]);
  }
  return true;
}

}  // namespace

Outcome<json> relaxation_fit_request(const JobService& service, const json& body) {
  if (!body.is_object())
    return Problem::bad_request("the body must be a JSON object: {\"job\", \"column\", \"strain_min\", "
                                "\"strain_max\"} or {\"points\": [[strain, value], ...]}");
  const bool inline_form = body.contains("points");
  for (auto it = body.begin(); it != body.end(); ++it) {
    const std::string& k = it.key();
    const bool job_key = k == "job" || k == "column" || k == "strain_min" || k == "strain_max";
    if (k != "points" && !job_key) return Problem::bad_request("unknown key " + k, k);
    if (inline_form && job_key)
      return Problem::bad_request("give either \"points\" or \"job\" (with \"column\", \"strain_min\", "
                                  "\"strain_max\"), not both",
                                  k);
  }
  std::vector<double> strain, value;
  if (inline_form) {
    if (auto r = read_points(body["points"], strain, value); !r.ok()) return r.problem();
  } else if (body.contains("job")) {
    if (auto r = read_job_column(service, body, strain, value); !r.ok()) return r.problem();
  } else {
    return Problem::bad_request(
        "give either \"job\" (with \"column\", \"strain_min\", \"strain_max\") or \"points\"", "job");
  }
  const analysis::RelaxationFitOutcome o = analysis::fit_relaxation(strain, value);
  if (!o.ok) {
    std::string field = inline_form ? "points" : "strain_min";
    if (o.problem.point != analysis::FitProblem::npos && inline_form)
      field = "points[" + std::to_string(o.problem.point) + "]";
    std::string where = inline_form ? "" : " (" + std::to_string(strain.size()) + " rows in the strain window)";
    return Problem::bad_request(field + ": " + o.problem.reason + where, field);
  }
  const analysis::RelaxationFit& f = o.fit;
  return json{{"A", finite_or_null(f.A)},
              {"B", finite_or_null(f.B)},
              {"C", finite_or_null(f.C)},
              {"std_errors", {{"A", finite_or_null(f.se_A)}, {"B", finite_or_null(f.se_B)}, {"C", finite_or_null(f.se_C)}}},
              {"rss", finite_or_null(f.rss)},
              {"points", f.points},
              {"bounded", f.bounded},
              {"law", "y = A exp(-B strain) + C"}};
}

}  // namespace lfdem::server
