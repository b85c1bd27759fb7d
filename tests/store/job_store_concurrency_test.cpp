// JobStore under concurrent threads and two store instances on one file: claims are
// exclusive and no "database is locked" reaches a caller.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <thread>

#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using testing::TempDir;

std::unique_ptr<JobStore> open_store(const TempDir& dir) {
  auto s = JobStore::open(database_path(dir.path()), make_posix_env());
  EXPECT_TRUE(s.ok()) << s.status().to_string();
  return s.ok() ? std::move(*s) : nullptr;
}

TEST(JobStoreConcurrency, ClaimIsExclusiveAcrossFourThreads) {
  TempDir dir;
  auto store = open_store(dir);
  ASSERT_TRUE(store);
  constexpr int kJobs = 240;
  for (int i = 0; i < kJobs; ++i) {
    NewJob nj;
    nj.spec = "{\"strain\": " + std::to_string(i) + "}";
    nj.priority = i % 3;
    ASSERT_TRUE(store->create(nj).ok());
  }
  auto other = open_store(dir);  // a second instance: another connection pool on the file
  std::mutex mu;
  std::vector<std::string> claimed;
  std::atomic<int> errors{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      JobStore& s = (t % 2) ? *other : *store;
      const std::string worker = "w" + std::to_string(t);
      for (;;) {
        auto c = s.claim_next(worker);
        if (!c.ok()) {
          ++errors;
          ADD_FAILURE() << c.status().to_string();
          return;
        }
        if (!c->has_value()) return;
        std::lock_guard<std::mutex> lock(mu);
        claimed.push_back((*c)->id);
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(errors.load(), 0);
  std::set<std::string> unique(claimed.begin(), claimed.end());
  EXPECT_EQ(claimed.size(), static_cast<std::size_t>(kJobs));
  EXPECT_EQ(unique.size(), static_cast<std::size_t>(kJobs));
  auto counts = store->count_by_state();
  LFDEM_ASSERT_OK(counts);
  EXPECT_EQ(counts->at(JobState::kRunning), kJobs);
  ListOptions all;
  all.limit = 1000;
  auto page = store->list(all);
  LFDEM_ASSERT_OK(page);
  ASSERT_EQ(page->jobs.size(), static_cast<std::size_t>(kJobs));
  for (const Job& j : page->jobs) EXPECT_EQ(j.attempts, 1) << j.id;
}

TEST(JobStoreConcurrency, ReadersAndWritersNeverSeeLockErrors) {
  TempDir dir;
  auto store = open_store(dir);
  auto second = open_store(dir);
  ASSERT_TRUE(store && second);
  std::vector<std::string> ids;
  for (int i = 0; i < 4; ++i) {
    NewJob nj;
    nj.spec = "{\"strain\": 10}";
    ids.push_back(store->create(nj)->job.id);
  }
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(store->claim_next("w" + std::to_string(i))->has_value());

  std::atomic<bool> stop{false};
  std::atomic<int> failures{0};
  std::mutex mu;
  std::string first_failure;
  auto note = [&](const Status& s) {
    if (s.ok()) return;
    ++failures;
    std::lock_guard<std::mutex> lock(mu);
    if (first_failure.empty()) first_failure = s.to_string();
  };
  std::vector<std::thread> threads;
  for (int w = 0; w < 2; ++w) {
    threads.emplace_back([&, w] {
      JobStore& s = w ? *second : *store;
      const std::string worker = "w" + std::to_string(w);
      for (int i = 0; i < 150; ++i) {
        Progress p;
        p.strain = i * 0.01;
        p.eta_r = 10.0 + i;
        note(s.update_progress(ids[w], worker, p));
        if (i % 10 == 0)
          note(s.record_checkpoint({ids[w], i * 0.01, "ckpt-" + std::to_string(i) + ".h5", "",
                                    100, "fnv1a64:0"}));
      }
    });
  }
  // A third writer submits and cancels jobs, taking the write lock in bursts.
  threads.emplace_back([&] {
    for (int i = 0; i < 40; ++i) {
      NewJob nj;
      nj.spec = "{\"strain\": 1}";
      nj.idempotency_key = "k" + std::to_string(i % 20);
      auto c = second->create(nj);
      if (!c.ok()) {
        note(c.status());
        continue;
      }
      if (c->created) {
        auto cancelled = second->cancel(c->job.id);
        if (!cancelled.ok()) note(cancelled.status());
      }
    }
  });
  for (int r = 0; r < 4; ++r) {
    threads.emplace_back([&, r] {
      JobStore& s = r % 2 ? *second : *store;
      while (!stop.load()) {
        auto g = s.get(ids[r % 2]);
        if (!g.ok()) note(g.status());
        auto l = s.list({});
        if (!l.ok()) note(l.status());
        auto c = s.count_by_state();
        if (!c.ok()) note(c.status());
      }
    });
  }
  for (std::size_t i = 0; i < 3; ++i) threads[i].join();
  stop = true;
  for (std::size_t i = 3; i < threads.size(); ++i) threads[i].join();
  EXPECT_EQ(failures.load(), 0) << first_failure;
  auto j = store->get(ids[1]);
  LFDEM_ASSERT_OK(j);
  EXPECT_DOUBLE_EQ(j->progress.strain, 1.49);
  EXPECT_EQ(j->checkpoints.size(), 15u);
}

}  // namespace
}  // namespace lfdem::store
