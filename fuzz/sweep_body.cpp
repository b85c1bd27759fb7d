// libFuzzer target: the sweep API's request bodies (server sweep_body.hpp). The input is the
// body of POST /v1/sweeps, optionally followed by a line "---" and the body of
// POST /v1/sweeps/{id}/points against the sweep the first one made. Every point is checked with
// check_submission, as POST /v1/jobs checks a job (a from_job spec is refused here: it needs the
// job store). Checks: no request makes more than kMaxSweepPoints points, points are numbered
// from where the sweep left off, and the store's texts (values, axes) are JSON again. A product
// of long axes that were not bounded would show as an out-of-memory or a timeout.
#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "lfdem/server/spec_bridge.hpp"
#include "parse/sweep_body.hpp"

namespace {

namespace sv = lfdem::server;

sv::Outcome<sv::Submission> check(const nlohmann::json& body) {
  auto sub = sv::check_submission(body);
  if (sub.ok() && sub->from_job)
    return sv::Problem::bad_request("from_job needs the job store", "configuration.from_job");
  return sub;
}

void check_points(const std::vector<lfdem::store::NewSweepPoint>& points) {
  if (points.size() > static_cast<std::size_t>(sv::kMaxSweepPoints)) __builtin_trap();
  for (const auto& p : points)
    if (!nlohmann::json::parse(p.values, nullptr, false).is_object()) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t cut = text.find("\n---\n");
  const auto first = nlohmann::ordered_json::parse(text.substr(0, cut), nullptr, false);
  if (first.is_discarded()) return 0;
  auto made = sv::sweep_from_body(first, check);
  if (!made.ok()) {
    if (made.problem().status != 400) __builtin_trap();
    return 0;
  }
  check_points(made->points);
  if (!nlohmann::json::parse(made->axes, nullptr, false).is_array()) __builtin_trap();
  // A chain: every link follows the one before it unless it starts a chain, and the points
  // with a job now are exactly the links at step 0, at their links' indices.
  if (made->chain) {
    std::size_t first = 0;
    for (std::size_t i = 0; i < made->links.size(); ++i) {
      const auto& l = made->links[i];
      if (l.index != static_cast<int>(i)) __builtin_trap();
      if ((l.step == 0) != !l.after.has_value()) __builtin_trap();
      if (l.after && *l.after != l.index - 1) __builtin_trap();
      if (l.step == 0) {
        if (first >= made->points.size() || made->points[first].index != l.index) __builtin_trap();
        ++first;
      }
    }
    if (first != made->points.size()) __builtin_trap();
  } else if (!made->links.empty()) {
    __builtin_trap();
  }
  if (cut == std::string::npos) return 0;

  lfdem::store::Sweep sweep;  // as the store would hold it
  sweep.id = "s-000001";
  sweep.name = made->name;
  sweep.mode = made->mode;
  sweep.replicas = made->replicas;
  sweep.base = made->base;
  sweep.axes = made->axes;
  sweep.chain = made->chain;
  for (std::size_t i = 0; i < made->points.size(); ++i) {
    lfdem::store::SweepPoint p;
    p.index = static_cast<int>(i);
    p.values = made->points[i].values;
    p.replica = made->points[i].replica;
    p.job_id = "j-" + std::to_string(i);
    sweep.points.push_back(p);
  }
  const auto second = nlohmann::ordered_json::parse(text.substr(cut + 5), nullptr, false);
  if (second.is_discarded()) return 0;
  auto more = sv::addition_from_body(sweep, second, check);
  if (!more.ok()) {
    // 409 only for a chained sweep, whose points are fixed.
    if (more.problem().status != (sweep.chain ? 409 : 400)) __builtin_trap();
    return 0;
  }
  check_points(more->points);
  return 0;
}
