// The smallest valid run spec the spec tests start from (30 generated particles, stress
// control, 0.5 strain units); each test changes the part it is about.
#pragma once

#include <nlohmann/json.hpp>

namespace lfdem::spec_test {

inline nlohmann::json minimal() {
  return nlohmann::json::parse(R"({
    "configuration": {"generate": {"particles": 30, "phi": 0.4, "size_ratio": 1.4,
                                   "large_fraction": 0.5, "seed": 9}},
    "control": {"stress": 2.0},
    "strain": 0.5
  })");
}

}  // namespace lfdem::spec_test
