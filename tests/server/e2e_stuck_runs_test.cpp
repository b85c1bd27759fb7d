// Runs that never reach their next output point must still stop (issue 14 item 5): a real
// daemon with one worker and a job whose first output interval takes far longer than the test.
// SIGTERM must end the process within the run driver's grace (kStopGraceSeconds = 5 s) plus a
// margin, and a cancel must free the worker for the next queued job within the same bound.
// Before the stop request reached the engine's step loop, both waited for the output point.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "harness.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// The lowest accepted rate with one output point at the end: the repulsion holds the step near
// disp_max of motion, so the first row is hours away at this N.
json stuck_spec() {
  json s = small_spec(1.0, 1.0, 200, 5);
  s["control"] = {{"rate", 1e-4}};
  s["output"] = {{"every_strain", 1.0}, {"checkpoint_every_strain", 1.0}};
  return s;
}

// The grace of a pause or shutdown, the checkpoint-free exit and a loaded machine's slack.
constexpr auto kBound = std::chrono::seconds(20);

json wait_running(Http& http, const std::string& id) {
  return wait_for_job(
      http, id, [](const json& j) { return j["state"] == "running"; }, std::chrono::seconds(60));
}

TEST(StuckRunsE2E, SigtermEndsTheDaemonWithinTheBound) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--workers", "1"});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string id = submit(http, stuck_spec());
  ASSERT_FALSE(id.empty());
  ASSERT_EQ(wait_running(http, id)["state"], "running") << d.log();
  std::this_thread::sleep_for(std::chrono::seconds(2));  // well inside the step loop
  ASSERT_EQ(http.get("/v1/jobs/" + id).json()["progress"]["strain"].get<double>(), 0.0);
  const auto t0 = Clock::now();
  const int rc = d.signal_and_wait(SIGTERM, std::chrono::seconds(120));
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("lfdemd exited %.2f s after SIGTERM with a job at strain 0\n", took);
  EXPECT_EQ(rc, 0) << d.log();
  EXPECT_LT(took, std::chrono::duration<double>(kBound).count()) << d.log();
  // The job went back to the queue (released, not failed): a restart runs it again.
  EXPECT_EQ(d.log().find("release on shutdown"), std::string::npos) << d.log();
  DaemonProcess again(dir.file("data"), {"--workers", "1"});
  ASSERT_TRUE(again.start()) << again.log();
  Http http2(again.port());
  const json after = wait_running(http2, id);
  EXPECT_EQ(after["state"], "running") << again.log();
  EXPECT_EQ(after["attempts"], 2) << after.dump();
}

TEST(StuckRunsE2E, CancelFreesTheWorkerForTheNextJob) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--workers", "1"});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string stuck = submit(http, stuck_spec());
  ASSERT_EQ(wait_running(http, stuck)["state"], "running") << d.log();
  const std::string next = submit(http, small_spec(0.05, 1.0, 30, 7));
  std::this_thread::sleep_for(std::chrono::seconds(1));
  EXPECT_EQ(http.get("/v1/jobs/" + next).json()["state"], "queued");
  ASSERT_EQ(http.post("/v1/jobs/" + stuck + "/cancel", "").status, 200);
  const auto t0 = Clock::now();
  json started = wait_for_job(
      http, next, [](const json& j) { return j["state"] != "queued"; }, kBound);
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("the next job left the queue %.2f s after the cancel\n", took);
  ASSERT_NE(started["state"], "queued") << d.log();
  EXPECT_EQ(wait_for_job(http, next, is_terminal, std::chrono::seconds(60))["state"], "completed")
      << d.log();
  EXPECT_EQ(http.get("/v1/jobs/" + stuck).json()["state"], "cancelled");
}

}  // namespace
}  // namespace lfdem::testing
