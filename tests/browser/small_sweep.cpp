// A small real sweep (see small_sweep.hpp).
#include "small_sweep.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace lfdem::testing {

using nlohmann::json;

json small_sweep_request() {
  json base = small_spec(0.3, 1.0, 40);
  return json{{"name", "dashboard test"},
              {"base", base},
              {"axes", {{"control.stress", {1.0, 10.0}},
                        {"configuration.generate.phi", {0.4, 0.45, 0.5}}}},
              {"replicas", 1}};
}

int points_in(const json& sweep, const std::string& state) {
  int n = 0;
  for (const auto& p : sweep.value("points", json::array())) n += p.value("state", "") == state;
  return n;
}

json run_small_sweep(Http& http, std::chrono::seconds timeout) {
  auto made = http.post_json("/v1/sweeps", small_sweep_request());
  EXPECT_EQ(made.status, 202) << made.body;
  const json doc = made.json();
  if (made.status / 100 != 2 || !doc.contains("id")) return json::object();
  const std::string path = "/v1/sweeps/" + doc["id"].get<std::string>();
  const auto until = std::chrono::steady_clock::now() + timeout;
  json sweep;
  do {
    sweep = http.get(path).json();
    if (points_in(sweep, "queued") + points_in(sweep, "running") == 0 &&
        sweep.value("points", json::array()).size() > 0)
      return sweep;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  } while (std::chrono::steady_clock::now() < until);
  ADD_FAILURE() << "the sweep did not finish in time: " << sweep.dump();
  return sweep;
}

}  // namespace lfdem::testing
