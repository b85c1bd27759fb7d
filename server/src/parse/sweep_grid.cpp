// Sweep grids: axes, product and zip, and one validated run spec per point.
#include "parse/sweep_grid.hpp"

namespace lfdem::server {

using nlohmann::json;
using nlohmann::ordered_json;

namespace {

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : path) {
    if (c == '.') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

std::string describe_point(int index, const json& values, int replica, int replicas) {
  std::string s = "grid point " + std::to_string(index) + " (";
  bool first = true;
  for (auto it = values.begin(); it != values.end(); ++it) {
    s += (first ? "" : ", ") + it.key() + "=" + it.value().dump();
    first = false;
  }
  if (replicas > 1) s += std::string(first ? "" : ", ") + "replica " + std::to_string(replica);
  return s + ")";
}

// Sets `value` at `path` in `spec`, creating missing objects on the way.
Done set_path(json& spec, const std::string& path, const json& value, const std::string& where) {
  const std::vector<std::string> parts = split_path(path);
  json* node = &spec;
  std::string prefix;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    prefix += (i ? "." : "") + parts[i];
    if (!node->contains(parts[i])) (*node)[parts[i]] = json::object();
    node = &(*node)[parts[i]];
    if (!node->is_object())
      return Problem::bad_request(where + ": " + prefix + " is not an object in the base spec",
                                  path);
  }
  (*node)[parts.back()] = value;
  return done();
}

// The axis a parser error belongs to: the axis equal to its field, inside it, or containing it.
const SweepAxis* blamed_axis(const SweepAxes& axes, const std::string& field) {
  auto within = [](const std::string& a, const std::string& b) {  // a == b or a is under b
    return a == b || (a.size() > b.size() && a.compare(0, b.size(), b) == 0 && a[b.size()] == '.');
  };
  for (const SweepAxis& a : axes)
    if (within(field, a.path) || within(a.path, field)) return &a;
  return nullptr;
}

}  // namespace

Outcome<SweepAxes> parse_axes(const ordered_json& axes, const std::string& field) {
  if (!axes.is_object() || axes.empty())
    return Problem::bad_request(
        field + " must be a non-empty object {\"<dotted path>\": [values, ...]}", field);
  SweepAxes out;
  for (auto it = axes.begin(); it != axes.end(); ++it) {
    const std::string& path = it.key();
    for (const std::string& part : split_path(path))
      if (part.empty())
        return Problem::bad_request("axis \"" + path + "\" is not a dotted path (empty segment)",
                                    path);
    if (path == "name" || path == "priority")
      return Problem::bad_request("axis " + path + " is not part of the run spec", path);
    if (!it.value().is_array() || it.value().empty())
      return Problem::bad_request("axis " + path + " must be a non-empty array of values", path);
    SweepAxis a{path, {}};
    for (const auto& v : it.value()) a.values.push_back(json::parse(v.dump()));
    out.push_back(std::move(a));
  }
  return out;
}

json axes_to_store(const SweepAxes& axes) {
  json out = json::array();
  for (const SweepAxis& a : axes) out.push_back(json::array({a.path, a.values}));
  return out;
}

SweepAxes axes_from_store(const std::string& text) {
  SweepAxes out;
  json j = json::parse(text, nullptr, false);
  if (!j.is_array()) return out;
  for (const auto& pair : j)
    if (pair.is_array() && pair.size() == 2 && pair[0].is_string() && pair[1].is_array())
      out.push_back({pair[0].get<std::string>(), pair[1].get<std::vector<json>>()});
  return out;
}

ordered_json axes_document(const SweepAxes& axes) {
  ordered_json out = ordered_json::object();
  for (const SweepAxis& a : axes) {
    ordered_json vals = ordered_json::array();
    for (const json& v : a.values) vals.push_back(ordered_json::parse(v.dump()));
    out[a.path] = std::move(vals);
  }
  return out;
}

Outcome<std::vector<std::vector<json>>> grid_of(const SweepAxes& axes, const std::string& mode) {
  std::vector<std::vector<json>> combos;
  if (mode == "zip") {
    const std::size_t n = axes.front().values.size();
    for (const SweepAxis& a : axes)
      if (a.values.size() != n)
        return Problem::bad_request("mode zip needs axes of equal length: " +
                                        axes.front().path + " has " + std::to_string(n) + ", " +
                                        a.path + " has " + std::to_string(a.values.size()),
                                    "axes");
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<json> c;
      for (const SweepAxis& a : axes) c.push_back(a.values[i]);
      combos.push_back(std::move(c));
    }
    return combos;
  }
  if (mode != "product") return Problem::bad_request("mode must be product or zip", "mode");
  double total = 1;
  for (const SweepAxis& a : axes) total *= static_cast<double>(a.values.size());
  if (total > kMaxSweepPoints)
    return Problem::bad_request("the grid has " + std::to_string(static_cast<long long>(total)) +
                                    " points, more than " + std::to_string(kMaxSweepPoints),
                                "axes");
  combos.push_back({});
  for (const SweepAxis& a : axes) {
    std::vector<std::vector<json>> next;
    for (const auto& c : combos)
      for (const json& v : a.values) {
        auto d = c;
        d.push_back(v);
        next.push_back(std::move(d));
      }
    combos = std::move(next);
  }
  return combos;
}

json point_values(const SweepAxes& axes, const std::vector<json>& combo) {
  json values = json::object();
  for (std::size_t i = 0; i < axes.size(); ++i) values[axes[i].path] = combo[i];
  return values;
}

Outcome<std::vector<BuiltPoint>> build_points(const json& base, const SweepAxes& axes,
                                              const std::vector<std::vector<json>>& combos,
                                              int replicas, int first_index,
                                              const SubmissionCheck& check) {
  if (static_cast<double>(combos.size()) * replicas > kMaxSweepPoints)
    return Problem::bad_request("grid x replicas exceeds " + std::to_string(kMaxSweepPoints) +
                                    " points",
                                "replicas");
  std::vector<BuiltPoint> out;
  int index = first_index;
  for (const auto& combo : combos) {
    const json values = point_values(axes, combo);
    json spec = base;
    for (std::size_t i = 0; i < axes.size(); ++i) {
      const std::string where = describe_point(index, values, 0, 1);
      if (Done d = set_path(spec, axes[i].path, combo[i], where); !d.ok()) return d.problem();
    }
    std::int64_t seed0 = 0;
    for (int r = 0; r < replicas; ++r, ++index) {
      json replica_spec = spec;
      if (r > 0) replica_spec["configuration"]["generate"]["seed"] = seed0 + r;
      auto sub = check(replica_spec);
      if (!sub.ok()) {
        const Problem& p = sub.problem();
        const SweepAxis* axis = blamed_axis(axes, p.field);
        const std::string where = describe_point(index, values, r, replicas);
        if (!axis)
          return Problem::bad_request(where + ": the base spec is refused: " + p.detail,
                                      "base." + p.field);
        return Problem::bad_request(where + ": " + p.detail, axis->path);
      }
      if (r == 0 && replicas > 1) {
        const json canon = json::parse(sub->spec_text);
        const json* gen = canon.contains("configuration") &&
                                  canon["configuration"].contains("generate")
                              ? &canon["configuration"]["generate"]
                              : nullptr;
        if (!gen || !gen->contains("seed") || !(*gen)["seed"].is_number_integer())
          return Problem::bad_request(
              "replicas > 1 repeats each point with generator seeds base + 0..k-1, and needs a "
              "generated configuration (configuration.generate); this base has none",
              "replicas");
        seed0 = (*gen)["seed"].get<std::int64_t>();
      }
      BuiltPoint bp;
      bp.values = values;
      bp.replica = r;
      bp.index = index;
      bp.submission = std::move(sub.value());
      out.push_back(std::move(bp));
    }
  }
  return out;
}

}  // namespace lfdem::server
