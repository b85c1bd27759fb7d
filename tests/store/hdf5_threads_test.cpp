// Several workers write checkpoints and results of their own jobs at once, while a reader
// follows the logs: the HDF5 library is shared by all of them.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "lfdem/store/checkpoint.hpp"
#include "lfdem/store/results_file.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using testing::TempDir;

TEST(Hdf5Threads, WorkersWriteTheirOwnFilesConcurrently) {
  TempDir dir;
  auto env = make_posix_env();
  constexpr int kWorkers = 4, kSteps = 30;
  std::atomic<int> failures{0};
  std::atomic<bool> done{false};
  std::vector<std::thread> threads;
  for (int w = 0; w < kWorkers; ++w) {
    threads.emplace_back([&, w] {
      const std::string jdir = dir.path() + "/jobs/j-00000" + std::to_string(w);
      auto results = ResultsFile::open(env, jdir, "{}");
      if (!results.ok()) {
        ++failures;
        return;
      }
      EngineState s;
      s.radii.assign(50, 1.0);
      s.positions.assign(150, 0.5 + w);
      s.displacement.assign(150, 0.0);
      s.rng_state = "state";
      for (int i = 1; i <= kSteps; ++i) {
        Sample row;
        row.strain = i * 0.1;
        row.eta_r = w + i;
        if (!(*results)->append({row}).ok()) ++failures;
        if (i % 5 == 0) {
          s.strain = row.strain;
          auto c = write_checkpoint(*env, jdir, s, "{}", "v");
          if (!c.ok() || !read_checkpoint(*env, c->path, c->checksum).ok()) ++failures;
        }
      }
      auto back = (*results)->read();
      if (!back.ok() || back->size() != static_cast<std::size_t>(kSteps) ||
          back->back().eta_r != w + kSteps)
        ++failures;
      if (!(*results)->close().ok()) ++failures;
    });
  }
  std::thread reader([&] {
    while (!done.load())
      for (int w = 0; w < kWorkers; ++w)
        if (!read_timeseries(*env, dir.path() + "/jobs/j-00000" + std::to_string(w)).ok())
          ++failures;
  });
  for (auto& t : threads) t.join();
  done = true;
  reader.join();
  EXPECT_EQ(failures.load(), 0);
}

}  // namespace
}  // namespace lfdem::store
