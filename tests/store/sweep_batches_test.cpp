// A sweep's points against a real SQLite file: the cap on the points a sweep
// holds, over its creation and every addition, and the batched inserts
// (kSweepPointsPerTransaction per write transaction, so a large addition never
// holds the write lock for long).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using testing::TempDir;

NewSweepPoint point_number(int i) {
  NewSweepPoint p;
  p.values = R"({"control.stress":)" + std::to_string(i) + "}";
  p.job_spec =
      R"({"control":{"stress":)" + std::to_string(i) + R"(},"strain":1})";
  p.target_strain = 1;
  p.job_name = "point";
  return p;
}

std::vector<NewSweepPoint> points(int from, int to) {
  std::vector<NewSweepPoint> out;
  for (int i = from; i < to; ++i)
    out.push_back(point_number(i));
  return out;
}

NewSweep sweep_of(std::vector<NewSweepPoint> pts) {
  NewSweep ns;
  ns.name = "big";
  ns.base = R"({"strain":1})";
  ns.axes = R"([["control.stress",[1]]])";
  ns.body_hash = "fnv1a64:0000000000000002";
  ns.points = std::move(pts);
  return ns;
}

class SweepBatchesTest : public ::testing::Test {
protected:
  void SetUp() override {
    auto s = JobStore::open(database_path(dir_.path()), make_posix_env());
    ASSERT_TRUE(s.ok()) << s.status().to_string();
    store_ = std::move(*s);
  }
  TempDir dir_;
  std::unique_ptr<JobStore> store_;
};

TEST_F(SweepBatchesTest, AddingPointsPastTheCapIsRefusedAndChangesNothing) {
  auto made = store_->create_sweep(sweep_of(points(0, kMaxPointsPerSweep - 1)));
  LFDEM_ASSERT_OK(made);
  const std::string id = made->sweep.id;
  ASSERT_EQ(made->sweep.points.size(),
            static_cast<std::size_t>(kMaxPointsPerSweep - 1));

  // Points the sweep already holds do not count; two new ones are one too many.
  std::vector<NewSweepPoint> more =
      points(kMaxPointsPerSweep - 10, kMaxPointsPerSweep + 1);
  std::vector<int> added;
  auto refused =
      store_->add_sweep_points(id, R"([["changed",[]]])", more, &added);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), ErrorCode::kConflict);
  EXPECT_NE(refused.status().message().find(std::to_string(kMaxPointsPerSweep)),
            std::string::npos)
      << refused.status().to_string();
  EXPECT_TRUE(added.empty());
  auto after = store_->get_sweep(id);
  LFDEM_ASSERT_OK(after);
  EXPECT_EQ(after->points.size(),
            static_cast<std::size_t>(kMaxPointsPerSweep - 1));
  EXPECT_EQ(after->axes, R"([["control.stress",[1]]])")
      << "a refused addition changed the axes";

  // Up to the cap is fine, and then not one more.
  auto last = store_->add_sweep_points(id, after->axes,
                                       points(0, kMaxPointsPerSweep), &added);
  LFDEM_ASSERT_OK(last);
  EXPECT_EQ(added, std::vector<int>{kMaxPointsPerSweep - 1});
  auto over = store_->add_sweep_points(id, after->axes, {point_number(-1)});
  EXPECT_EQ(over.status().code(), ErrorCode::kConflict);
}

TEST_F(SweepBatchesTest, PointsGoInSeveralTransactions) {
  // A directory in the way of the job the 261st point would make fails that
  // point's insert: the batches before it are committed (each transaction is
  // one batch), the failing batch is not. In one transaction for all points,
  // nothing at all would be stored.
  const int fail_at = kSweepPointsPerTransaction + 10; // 0-based point index
  std::filesystem::create_directories(
      job_dir(dir_.path(),
              "j-" + std::string(6 - std::to_string(fail_at + 1).size(), '0') +
                  std::to_string(fail_at + 1)));
  auto made =
      store_->create_sweep(sweep_of(points(0, kSweepPointsPerTransaction * 2)));
  ASSERT_FALSE(made.ok());
  EXPECT_EQ(made.status().code(), ErrorCode::kConflict)
      << made.status().to_string();
  auto sweeps = store_->list_sweeps();
  LFDEM_ASSERT_OK(sweeps);
  ASSERT_EQ(sweeps->size(), 1u);
  EXPECT_EQ(sweeps->front().points.size(),
            static_cast<std::size_t>(kSweepPointsPerTransaction));
}

TEST_F(SweepBatchesTest, ASubmitDuringATenThousandPointInsertIsNotStarved) {
  // The sweep's batches commit and begin again at once; SQLite's busy handler
  // makes a waiting writer sleep and retry, so without a first-come turn at
  // the write lock a submit waited behind the whole insert (22.7 s measured).
  // With it, a submit waits for one batch at most.
  using Clock = std::chrono::steady_clock;
  std::atomic<bool> inserting{true};
  double insert_s = 0;
  std::thread sweep([&] {
    const auto t0 = Clock::now();
    auto made = store_->create_sweep(sweep_of(points(0, kMaxPointsPerSweep)));
    insert_s = std::chrono::duration<double>(Clock::now() - t0).count();
    EXPECT_TRUE(made.ok()) << made.status().to_string();
    inserting = false;
  });
  // Submits while the insert runs (after its first batch is in).
  while (inserting) {
    auto sweeps = store_->list_sweeps();
    if (sweeps.ok() && !sweeps->empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  double max_wait_s = 0;
  int submits = 0;
  for (int i = 0; inserting; ++i) {
    NewJob nj;
    nj.name = "concurrent";
    nj.spec = R"({"control":{"stress":)" + std::to_string(1e6 + i) + "}}";
    nj.target_strain = 1;
    const auto t0 = Clock::now();
    auto r = store_->create(nj);
    const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
    ASSERT_TRUE(r.ok()) << r.status().to_string();
    max_wait_s = std::max(max_wait_s, waited);
    ++submits;
  }
  sweep.join();
  std::printf("[figure] %d points in %.2f s (%.1f ms per transaction of %d); "
              "%d concurrent submits, longest %.3f s\n",
              kMaxPointsPerSweep, insert_s,
              1e3 * insert_s / (kMaxPointsPerSweep / kSweepPointsPerTransaction),
              kSweepPointsPerTransaction, submits, max_wait_s);
  // Each submit waits for one batch at most, so many fit into the insert; a
  // starved one waits for most of it (1 submit, 1.7 s of 1.8 s, before the
  // turn was fair).
  EXPECT_LT(max_wait_s, 2.0) << "a submit waited behind the sweep's insert";
  EXPECT_LT(max_wait_s, insert_s / 4) << "a submit waited behind most of it";
  EXPECT_GE(submits, 10) << "submits did not get turns during the insert";
}

} // namespace
} // namespace lfdem::store
