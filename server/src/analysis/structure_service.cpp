// Snapshots, structure measures and the relaxation fit (see structure_service.hpp).
#include "lfdem/server/structure_service.hpp"

#include <cmath>
#include <limits>

#include "lfdem/analysis/relaxation_fit.hpp"
#include "lfdem/analysis/structure.hpp"
#include "lfdem/server/spec_bridge.hpp"
#include "lfdem/store/frame_export.hpp"
#include "lfdem/store/frame_structure.hpp"
#include "lfdem/store/layout.hpp"
#include "lfdem/store/snapshot_file.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(); }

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
                                      const std::string& index, const std::string& format) {
  auto dir = job_dir_of(service, id);
  if (!dir.ok()) return dir.problem();
  std::uint64_t k = 0;
  if (index.empty() || index.size() > 12 || index.find_first_not_of("0123456789") != std::string::npos)
    return Problem::bad_request("must be a frame index (0, 1, ...) from GET /v1/jobs/" + id + "/snapshots", "index");
  k = std::stoull(index);
  std::optional<store::ExportFormat> text_format;
  if (!format.empty() && format != "json") {
    text_format = store::parse_export_format(format);
    if (!text_format)
      return Problem::bad_request(std::string("must be one of json, ") + store::export_format_names(), "format");
  }
  auto frame = store::read_snapshot(*service.env(), dir.value(), k);
  if (!frame.ok()) return problem_from(frame.status());
  if (!text_format) return SnapshotReply{frame_json(*frame, k).dump(), "application/json"};
  return SnapshotReply{store::export_frame(*frame, *text_format, k), "text/plain; charset=utf-8"};
}

Outcome<json> structure_document(const JobService& service, const std::string& id) {
  auto dir = job_dir_of(service, id);
  if (!dir.ok()) return dir.problem();
  auto list = store::list_snapshots(*service.env(), dir.value());
  if (!list.ok()) return problem_from(list.status());
  auto window = service.discard_strain(id);
  if (!window.ok()) return window.problem();
  const double discard = window.value();
  json frames = json::array();
  std::optional<analysis::PairDistribution> gr;
  double strain_min = std::numeric_limits<double>::quiet_NaN();
  for (const auto& info : *list) {
    auto f = store::read_snapshot(*service.env(), dir.value(), info.index);
    if (!f.ok()) return problem_from(f.status());
    const store::FrameStructure s = store::frame_structure(*f);
    frames.push_back({{"index", info.index},
                      {"strain", f->strain},
                      {"psi", {{"small", s.small.psi}, {"large", s.large.psi}}},
                      {"layer_spacing", {{"small", s.small.spacing}, {"large", s.large.spacing}}},
                      {"psi_baseline", {{"small", s.small.random_baseline}, {"large", s.large.random_baseline}}},
                      {"count", {{"small", s.small.count}, {"large", s.large.count}}},
                      {"contacts_per_particle", {{"ss", s.contacts.ss}, {"sl", s.contacts.sl}, {"ll", s.contacts.ll}}}});
    if (f->strain + 1e-12 < discard) continue;
    if (!gr) {
      gr.emplace(std::min({kGrMax, 0.5 * f->Lx, 0.5 * f->Ly, 0.5 * f->Lz}), kGrBin);
      strain_min = f->strain;
    }
    store::add_to_pair_distribution(*gr, *f);
  }
  json g_r{{"r", nullptr}, {"ss", nullptr}, {"sl", nullptr}, {"ll", nullptr},
           {"strain_min", finite_or_null(strain_min)}, {"frames", gr ? gr->frames() : 0}};
  if (gr) {
    g_r["r"] = gr->r();
    g_r["ss"] = gr->g(0);
    g_r["sl"] = gr->g(1);
    g_r["ll"] = gr->g(2);
  }
  return json{{"id", id}, {"discard_strain", discard}, {"frames", std::move(frames)}, {"g_r", std::move(g_r)}};
}

Outcome<json> relaxation_fit_request(const JobService& service, const json& body) {
  if (!body.is_object()) return Problem::bad_request("the body must be a JSON object");
  std::vector<double> strain, value;
  if (body.contains("points")) {
    const json& pts = body["points"];
    if (!pts.is_array()) return Problem::bad_request("must be an array of [strain, value] pairs", "points");
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const std::string where = "points[" + std::to_string(i) + "]";
      if (!pts[i].is_array() || pts[i].size() != 2 || !pts[i][0].is_number() || !pts[i][1].is_number())
        return Problem::bad_request("must be a [strain, value] pair of numbers", where);
      strain.push_back(pts[i][0].get<double>());
      value.push_back(pts[i][1].get<double>());
    }
  } else if (body.contains("job")) {
    if (!body["job"].is_string()) return Problem::bad_request("must be a job id", "job");
    const std::string id = body["job"].get<std::string>();
    std::string column = "eta_r";
    if (body.contains("column")) {
      if (!body["column"].is_string()) return Problem::bad_request("must be a time-series column name", "column");
      column = body["column"].get<std::string>();
    }
    double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
    for (auto [key, target] : {std::pair<const char*, double*>{"strain_min", &lo}, {"strain_max", &hi}}) {
      if (!body.contains(key) || body[key].is_null()) continue;
      if (!body[key].is_number() || !std::isfinite(body[key].get<double>()))
        return Problem::bad_request("must be a finite number", key);
      *target = body[key].get<double>();
    }
    if (!(lo <= hi)) return Problem::bad_request("must not exceed strain_max", "strain_min");
    auto table = service.timeseries(id, column, "");
    if (!table.ok()) {
      Problem p = table.problem();
      if (p.status == 400) p.field = "column";
      return p;
    }
    for (const auto& row : table.value().rows) {
      if (row.size() < 2 || row[0] < lo || row[0] > hi) continue;
      strain.push_back(row[0]);
      value.push_back(row[1]);
    }
  } else {
    return Problem::bad_request("give either \"job\" (with \"column\", \"strain_min\", \"strain_max\") or \"points\"", "job");
  }
  const analysis::RelaxationFitOutcome o = analysis::fit_relaxation(strain, value);
  if (!o.ok) {
    std::string field = body.contains("points") ? "points" : "strain_min";
    if (o.problem.point != analysis::FitProblem::npos && body.contains("points"))
      field = "points[" + std::to_string(o.problem.point) + "]";
    return Problem::bad_request(o.problem.reason, field);
  }
  const analysis::RelaxationFit& f = o.fit;
  return json{{"A", f.A},
              {"B", f.B},
              {"C", f.C},
              {"std_errors", {{"A", finite_or_null(f.se_A)}, {"B", finite_or_null(f.se_B)}, {"C", finite_or_null(f.se_C)}}},
              {"rss", f.rss},
              {"points", f.points},
              {"bounded", f.bounded},
              {"law", "y = A exp(-B strain) + C"}};
}

}  // namespace lfdem::server
