// The plan of a chained sweep (sweep_body.hpp's parse_chain), without a daemon: the run order
// of each order, one chain per combination of the other axes wherever the chained axis sits,
// the numbering chain after chain, and the refusals naming the field.
#include <gtest/gtest.h>

#include "parse/sweep_body.hpp"

namespace lfdem::server {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

SweepAxes axes_of(const char* text) { return parse_axes(ordered_json::parse(text), "axes").value(); }

std::vector<double> chained(const ChainPlan& p, std::size_t at) {
  std::vector<double> v;
  for (const auto& c : p.combos) v.push_back(c[at].get<double>());
  return v;
}

TEST(SweepChainPlan, OrdersRunTheDistinctValuesUpDownAndBackDown) {
  const SweepAxes axes = axes_of(R"({"control.stress": [2, 0.5, 5, 2]})");
  auto plan = [&](const char* order) {
    auto p = parse_chain(ordered_json{{"axis", "control.stress"}, {"order", order}}, axes, 1,
                         "product");
    EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.problem().detail);
    return p.value();
  };
  EXPECT_EQ(chained(plan("up"), 0), (std::vector<double>{0.5, 2, 5}));
  EXPECT_EQ(chained(plan("down"), 0), (std::vector<double>{5, 2, 0.5}));
  const ChainPlan loop = plan("up-down");
  EXPECT_EQ(chained(loop, 0), (std::vector<double>{0.5, 2, 5, 2, 0.5}));
  EXPECT_EQ(loop.steps, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(SweepChainPlan, OneChainPerCombinationOfTheOtherAxesNumberedChainAfterChain) {
  // The chained axis in the middle: the combos keep the axes' order.
  const SweepAxes axes =
      axes_of(R"({"configuration.generate.phi": [0.5, 0.52], "control.stress": [1, 3],
                  "configuration.generate.seed": [1]})");
  auto p = parse_chain(ordered_json{{"axis", "control.stress"}, {"order", "up-down"}}, axes, 1,
                       "product");
  ASSERT_TRUE(p.ok());
  ASSERT_EQ(p->combos.size(), 6u);  // 2 chains of 1 3 1
  EXPECT_EQ(p->steps, (std::vector<int>{0, 1, 2, 0, 1, 2}));
  EXPECT_EQ(chained(p.value(), 1), (std::vector<double>{1, 3, 1, 1, 3, 1}));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(p->combos[i][0], 0.5);
  for (int i = 3; i < 6; ++i) EXPECT_EQ(p->combos[i][0], 0.52);
  for (const auto& c : p->combos) EXPECT_EQ(c[2], 1);
}

TEST(SweepChainPlan, RefusalsNameTheField) {
  const SweepAxes axes = axes_of(R"({"control.stress": [1, 2], "integrator": [{}]})");
  auto field = [&](ordered_json chain, int replicas = 1, const char* mode = "product") {
    auto p = parse_chain(chain, axes, replicas, mode);
    return p.ok() ? std::string("ok") : p.problem().field;
  };
  EXPECT_EQ(field({{"axis", "control.rate"}, {"order", "up"}}), "chain.axis");
  EXPECT_EQ(field({{"axis", "integrator"}, {"order", "up"}}), "chain.axis");  // not numbers
  EXPECT_EQ(field({{"order", "up"}}), "chain.axis");
  EXPECT_EQ(field({{"axis", "control.stress"}, {"order", "around"}}), "chain.order");
  EXPECT_EQ(field({{"axis", "control.stress"}, {"order", "up"}, {"x", 1}}), "chain.x");
  EXPECT_EQ(field(ordered_json::array()), "chain");
  EXPECT_EQ(field({{"axis", "control.stress"}, {"order", "up"}}, 3), "replicas");
  EXPECT_EQ(field({{"axis", "control.stress"}, {"order", "up"}}, 1, "zip"), "mode");
  EXPECT_EQ(field({{"axis", "control.stress"}, {"order", "up"}}), "ok");
}

}  // namespace
}  // namespace lfdem::server
