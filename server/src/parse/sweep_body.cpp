// The sweep API's request bodies -> what the store keeps (sweep_body.hpp).
#include "parse/sweep_body.hpp"

#include <algorithm>
#include <optional>
#include <set>

#include "lfdem/store/checksum.hpp"

namespace lfdem::server {

using nlohmann::json;
using nlohmann::ordered_json;

namespace {

const char* const kSweepKeys[] = {"name", "base", "axes", "replicas", "mode", "chain"};

std::vector<store::NewSweepPoint> to_store_points(const std::vector<BuiltPoint>& built,
                                                  const std::string& sweep_name, int priority) {
  std::vector<store::NewSweepPoint> out;
  for (const BuiltPoint& b : built) {
    store::NewSweepPoint p;
    p.values = b.values.dump();
    p.replica = b.replica;
    p.job_spec = b.submission.spec_text;
    p.target_strain = b.submission.target_strain;
    p.job_name = (sweep_name.empty() ? std::string("sweep") : sweep_name) + " #" +
                 std::to_string(b.index);
    p.priority = priority;
    out.push_back(std::move(p));
  }
  return out;
}

int base_priority(const json& base) {
  auto p = base.find("priority");
  return p != base.end() && p->is_number_integer() ? p->get<int>() : 0;
}

}  // namespace

Outcome<store::NewSweep> sweep_from_body(const ordered_json& body, const SubmissionCheck& check) {
  if (!body.is_object()) return Problem::bad_request("the body must be a JSON object", "sweep");
  for (auto it = body.begin(); it != body.end(); ++it)
    if (std::find(std::begin(kSweepKeys), std::end(kSweepKeys), it.key()) == std::end(kSweepKeys))
      return Problem::bad_request("unknown key " + it.key() +
                                      " (a sweep has name, base, axes, replicas, mode, chain)",
                                  it.key());
  std::string name;
  if (body.contains("name")) {
    if (!body["name"].is_string() || body["name"].get<std::string>().size() > 200)
      return Problem::bad_request("name must be a string of at most 200 characters", "name");
    name = body["name"].get<std::string>();
  }
  if (!body.contains("base") || !body["base"].is_object())
    return Problem::bad_request("base must be a run spec object", "base");
  int replicas = 1;
  if (body.contains("replicas")) {
    const auto& r = body["replicas"];
    if (!r.is_number_integer() || r.get<long long>() < 1 || r.get<long long>() > kMaxReplicas)
      return Problem::bad_request(
          "replicas must be an integer in [1, " + std::to_string(kMaxReplicas) + "]", "replicas");
    replicas = r.get<int>();
  }
  std::string mode = "product";
  if (body.contains("mode")) {
    if (!body["mode"].is_string()) return Problem::bad_request("mode must be product or zip", "mode");
    mode = body["mode"].get<std::string>();
  }
  if (!body.contains("axes")) return Problem::bad_request("axes is required", "axes");
  auto axes = parse_axes(body["axes"], "axes");
  if (!axes.ok()) return axes.problem();
  std::optional<ChainPlan> plan;
  if (body.contains("chain")) {
    auto parsed = parse_chain(body["chain"], axes.value(), replicas, mode);
    if (!parsed.ok()) return parsed.problem();
    plan = std::move(parsed.value());
  }
  auto combos = plan ? Outcome<std::vector<std::vector<json>>>(plan->combos)
                     : grid_of(axes.value(), mode);
  if (!combos.ok()) return combos.problem();
  const json base = json::parse(body["base"].dump());
  auto built = build_points(base, axes.value(), combos.value(), replicas, 0, check);
  if (!built.ok()) return built.problem();

  store::NewSweep ns;
  ns.name = name;
  ns.mode = mode;
  ns.replicas = replicas;
  ns.base = base.dump();
  ns.axes = axes_to_store(axes.value()).dump();
  ns.body_hash = store::fnv1a64_hex(json::parse(body.dump()).dump());  // key-sorted
  ns.points = to_store_points(built.value(), name, base_priority(base));
  if (plan) {
    // Every point is a link; only the chains' first points get their jobs now.
    std::vector<store::NewSweepPoint> first;
    for (std::size_t i = 0; i < ns.points.size(); ++i) {
      store::ChainLink l;
      l.index = static_cast<int>(i);
      l.step = plan->steps[i];
      if (l.step > 0) l.after = l.index - 1;
      l.values = ns.points[i].values;
      l.replica = ns.points[i].replica;
      l.job_spec = ns.points[i].job_spec;
      l.target_strain = ns.points[i].target_strain;
      l.job_name = ns.points[i].job_name;
      l.priority = ns.points[i].priority;
      l.state = l.step == 0 ? "submitted" : "waiting";
      if (l.step == 0) {
        first.push_back(ns.points[i]);
        first.back().index = l.index;
      }
      ns.links.push_back(std::move(l));
    }
    ns.points = std::move(first);
    ns.chain = store::SweepChain{plan->axis, plan->order};
  }
  return ns;
}

Outcome<ChainPlan> parse_chain(const ordered_json& chain, const SweepAxes& axes, int replicas,
                               const std::string& mode) {
  if (!chain.is_object())
    return Problem::bad_request(
        "chain must be an object {\"axis\": \"<axis path>\", \"order\": \"up\" | \"down\" | "
        "\"up-down\"}", "chain");
  for (auto it = chain.begin(); it != chain.end(); ++it)
    if (it.key() != "axis" && it.key() != "order")
      return Problem::bad_request("unknown key " + it.key() + " (a chain has axis and order)",
                                  "chain." + it.key());
  if (!chain.contains("axis") || !chain["axis"].is_string())
    return Problem::bad_request("chain.axis must name one of the sweep's axes", "chain.axis");
  ChainPlan plan;
  plan.axis = chain["axis"].get<std::string>();
  const SweepAxis* along = nullptr;
  for (const SweepAxis& a : axes)
    if (a.path == plan.axis) along = &a;
  if (!along)
    return Problem::bad_request("chain.axis " + plan.axis + " is not an axis of the sweep",
                                "chain.axis");
  plan.order = chain.contains("order") && chain["order"].is_string()
                   ? chain["order"].get<std::string>() : std::string();
  if (plan.order != "up" && plan.order != "down" && plan.order != "up-down")
    return Problem::bad_request("chain.order must be up, down or up-down", "chain.order");
  if (replicas > 1)
    return Problem::bad_request(
        "a chained sweep has no replicas (each chain starts from one configuration; submit one "
        "chained sweep per seed)", "replicas");
  if (mode != "product")
    return Problem::bad_request("a chained sweep needs mode product", "mode");
  std::vector<double> values;
  for (const json& v : along->values) {
    if (!v.is_number())
      return Problem::bad_request("chain.axis " + plan.axis + " must hold numbers to be ordered",
                                  "chain.axis");
    values.push_back(v.get<double>());
  }
  std::vector<json> sorted = along->values;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const json& a, const json& b) { return a.get<double>() < b.get<double>(); });
  sorted.erase(std::unique(sorted.begin(), sorted.end(),
                           [](const json& a, const json& b) {
                             return a.get<double>() == b.get<double>();
                           }),
               sorted.end());
  std::vector<json> run = sorted;
  if (plan.order == "down") std::reverse(run.begin(), run.end());
  if (plan.order == "up-down")
    for (std::size_t i = sorted.size() - 1; i-- > 0;) run.push_back(sorted[i]);
  // The other axes' product, in axis order; one chain per combination.
  SweepAxes others;
  std::size_t at = 0;
  for (std::size_t i = 0; i < axes.size(); ++i)
    if (axes[i].path == plan.axis) at = i; else others.push_back(axes[i]);
  std::vector<std::vector<json>> heads{{}};
  if (!others.empty()) {
    auto g = grid_of(others, "product");
    if (!g.ok()) return g.problem();
    heads = std::move(g.value());
  }
  if (static_cast<double>(heads.size()) * static_cast<double>(run.size()) > kMaxSweepPoints)
    return Problem::bad_request("the chains hold more than " + std::to_string(kMaxSweepPoints) +
                                    " points", "axes");
  for (const auto& h : heads)
    for (std::size_t s = 0; s < run.size(); ++s) {
      std::vector<json> combo = h;
      combo.insert(combo.begin() + static_cast<std::ptrdiff_t>(at), run[s]);
      plan.combos.push_back(std::move(combo));
      plan.steps.push_back(static_cast<int>(s));
    }
  return plan;
}

Outcome<SweepAddition> addition_from_body(const store::Sweep& sweep, const ordered_json& body,
                                          const SubmissionCheck& check) {
  if (sweep.chain)
    return Problem::conflict("sweep " + sweep.id + " is chained along " + sweep.chain->axis +
                             "; its points are fixed at submission (make a new sweep)");
  SweepAxes axes = axes_from_store(sweep.axes);
  const bool by_axes = body.is_object() && body.contains("axes");
  const bool by_points = body.is_object() && body.contains("points");
  if (by_axes == by_points || body.size() != 1)
    return Problem::bad_request(
        "the body must be {\"axes\": {\"path\": [values]}} or {\"points\": [{\"path\": v}, ...]}",
        "points");
  auto find_axis = [&](const std::string& path) -> SweepAxis* {
    for (auto& a : axes)
      if (a.path == path) return &a;
    return nullptr;
  };
  auto add_value = [](SweepAxis& a, const json& v) {
    if (std::find(a.values.begin(), a.values.end(), v) == a.values.end()) a.values.push_back(v);
  };
  std::vector<std::vector<json>> combos;
  if (by_axes) {
    auto extra = parse_axes(body["axes"], "axes");
    if (!extra.ok()) return extra.problem();
    for (const SweepAxis& e : extra.value())
      if (!find_axis(e.path))
        return Problem::bad_request(
            "axis " + e.path + " is not an axis of sweep " + sweep.id + " (a new axis would change "
            "every existing point; make a new sweep)", e.path);
    if (sweep.mode == "zip") {
      // Element-wise: every axis gets the same number of new values.
      SweepAxes fresh;
      for (const SweepAxis& a : axes) {
        const SweepAxis* e = nullptr;
        for (const auto& x : extra.value())
          if (x.path == a.path) e = &x;
        if (!e)
          return Problem::bad_request("a zip sweep needs new values for every axis; " + a.path +
                                          " has none", "axes");
        fresh.push_back(*e);
      }
      auto more = grid_of(fresh, "zip");
      if (!more.ok()) return more.problem();
      combos = std::move(more.value());
      for (std::size_t i = 0; i < axes.size(); ++i)
        for (const json& v : fresh[i].values) axes[i].values.push_back(v);
    } else {
      for (const SweepAxis& e : extra.value())
        for (const json& v : e.values) add_value(*find_axis(e.path), v);
      auto all = grid_of(axes, "product");
      if (!all.ok()) return all.problem();
      combos = std::move(all.value());  // the store skips the points the sweep already has
    }
  } else {
    const auto& pts = body["points"];
    if (!pts.is_array() || pts.empty())
      return Problem::bad_request("points must be a non-empty array of {\"path\": value}",
                                  "points");
    for (const auto& p : pts) {
      if (!p.is_object() || p.size() != axes.size())
        return Problem::bad_request("each point must give a value for every axis of the sweep",
                                    "points");
      std::vector<json> combo;
      for (SweepAxis& a : axes) {
        if (!p.contains(a.path))
          return Problem::bad_request("a point lacks axis " + a.path, "points");
        const json v = json::parse(p[a.path].dump());
        combo.push_back(v);
        add_value(a, v);
      }
      combos.push_back(std::move(combo));
    }
  }
  const int next = sweep.points.empty() ? 0 : sweep.points.back().index + 1;
  // Only the combinations the sweep lacks are built (and so validated and numbered).
  std::set<std::string> have;
  for (const auto& p : sweep.points) have.insert(p.values);
  std::vector<std::vector<json>> fresh;
  for (auto& c : combos)
    if (!have.count(point_values(axes, c).dump())) fresh.push_back(std::move(c));
  const json base = json::parse(sweep.base);
  auto built = build_points(base, axes, fresh, sweep.replicas, next, check);
  if (!built.ok()) return built.problem();
  return SweepAddition{std::move(axes),
                       to_store_points(built.value(), sweep.name, base_priority(base))};
}

}  // namespace lfdem::server
