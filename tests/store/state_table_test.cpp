// EngineState is one table (engine/include/lfdem/state_fields.def). These tests fail when a
// member of the struct is not in the table, or a field of the table does not survive a
// checkpoint, or a field is not covered by the checkpoint's checks.
#include <gtest/gtest.h>

#include <cstring>
#include <utility>

#include "lfdem/state.hpp"
#include "lfdem/store/checkpoint.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

// Converts to any member type: counts the members of an aggregate by brace-initialising it.
struct AnyMember {
  template <typename T>
  operator T() const;  // never defined: only used in unevaluated contexts
};
template <typename T, std::size_t... I>
constexpr auto initialisable(std::index_sequence<I...>)
    -> decltype(T{(static_cast<void>(I), AnyMember{})...}, true) {
  return true;
}
template <typename T, std::size_t... I>
constexpr bool initialisable(...) {
  return false;
}

// `version` plus the table's fields, and not one more: a member written into the struct by
// hand (outside state_fields.def) would reach no checkpoint.
static_assert(initialisable<EngineState>(std::make_index_sequence<1 + kStateFieldCount>()));
static_assert(!initialisable<EngineState>(std::make_index_sequence<2 + kStateFieldCount>()),
              "EngineState has a member that is not in state_fields.def");

// The bytes of every field, in table order.
std::vector<std::string> field_bytes(const EngineState& s) {
  std::vector<std::string> out;
  for_each_state_field(s, [&](const StateFieldInfo&, const auto& v) {
    using T = std::decay_t<decltype(v)>;
    if constexpr (std::is_arithmetic_v<T>)
      out.emplace_back(reinterpret_cast<const char*>(&v), sizeof v);
    else
      out.emplace_back(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0]));
  });
  return out;
}

EngineState valid_state() {
  EngineState s;
  s.radii = {1.0, 1.4, 1.0};
  s.positions.assign(9, 1.5);
  s.displacement.assign(9, 0.25);
  s.box = {8, 8, 8};
  s.pair_i = {0, 1};
  s.pair_j = {1, 2};
  s.pair_contact = {1, 2};
  s.pair_stretch.assign(6, 1e-3);
  s.rng_state = "42";
  return s;
}

// Changes one field (by index) to values no other field has, keeping its length.
void perturb(EngineState& s, std::size_t which) {
  std::size_t k = 0;
  for_each_state_field(s, [&](const StateFieldInfo&, auto& v) {
    using T = std::decay_t<decltype(v)>;
    if (k++ != which) return;
    const double mark = 1000.0 + static_cast<double>(which);
    if constexpr (std::is_same_v<T, std::string>) v += "-changed";
    else if constexpr (std::is_arithmetic_v<T>) v = static_cast<T>(v + mark);
    else
      for (auto& e : v) e = static_cast<std::decay_t<decltype(e)>>(e + mark);
  });
}

TEST(StateTable, EveryFieldSurvivesACheckpoint) {
  testing::TempDir dir;
  auto env = make_posix_env();
  const EngineState base = valid_state();
  for (std::size_t which = 0; which < kStateFieldCount; ++which) {
    EngineState s = base;
    perturb(s, which);
    ASSERT_NE(field_bytes(s)[which], field_bytes(base)[which]) << "field " << which;
    auto w = write_checkpoint(*env, dir.path(), s, "{}", "test");
    ASSERT_TRUE(w.ok()) << w.status().to_string();
    auto r = read_checkpoint(*env, w->path, w->checksum);
    ASSERT_TRUE(r.ok()) << r.status().to_string();
    EXPECT_EQ(field_bytes(r->state), field_bytes(s)) << "field " << which << " was not kept";
    EXPECT_EQ(r->state.version, s.version);
  }
}

TEST(StateTable, EveryArrayLengthIsChecked) {
  std::size_t k = 0;
  for (std::size_t which = 0; which < kStateFieldCount; ++which) {
    EngineState s = valid_state();
    ASSERT_EQ(state_length_error(s), "");
    bool is_array = false;
    k = 0;
    std::string name;
    for_each_state_field(s, [&](const StateFieldInfo& f, auto& v) {
      using T = std::decay_t<decltype(v)>;
      if (k++ != which) return;
      name = f.name;
      if constexpr (!std::is_arithmetic_v<T> && !std::is_same_v<T, std::string> &&
                    !std::is_same_v<T, StateBox>) {
        is_array = true;
        v.push_back(v.empty() ? 0 : v.back());
      }
    });
    if (!is_array || name == "radii" || name == "pair_i") continue;  // those define N and P
    EXPECT_NE(state_length_error(s).find(name), std::string::npos) << name;
    testing::TempDir dir;
    auto env = make_posix_env();
    auto w = write_checkpoint(*env, dir.path(), s, "{}", "test");
    EXPECT_FALSE(w.ok()) << name << " of the wrong length was written";
  }
}

}  // namespace
}  // namespace lfdem::store
