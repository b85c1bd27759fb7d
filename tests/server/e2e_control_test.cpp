// End-to-end job control and concurrency: pause/resume/extend/cancel on a running daemon,
// server-sent events and their bound, and two workers with a client polling status and
// time series in a loop without a single error (no "database is locked" anywhere).
#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <thread>

#include "harness.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;

void expect_regular(const json& ts, double target) {
  const auto rows = rows_of(ts);
  ASSERT_FALSE(rows.empty());
  for (std::size_t i = 1; i < rows.size(); ++i)
    ASSERT_NEAR(rows[i][0] - rows[i - 1][0], 0.01, 1e-9) << "row " << i;
  EXPECT_NEAR(rows.back()[0], target, 1e-9);
}

// Equal to the last bit (two NaNs of a column that has no value are equal).
bool same_bits(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(ControlE2E, PauseResumeExtendCancel) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const json spec = small_spec(0.25, 1.0, 60, 11);
  const std::string id = submit(http, spec);
  ASSERT_FALSE(id.empty());
  json started = wait_for_job(
      http, id, [](const json& j) { return j["progress"]["strain"].get<double>() > 0.02; },
      std::chrono::seconds(30), std::chrono::milliseconds(10));
  ASSERT_GT(started["progress"]["strain"].get<double>(), 0.02) << started.dump() << d.log();

  HttpReply p = http.post("/v1/jobs/" + id + "/pause", "");
  ASSERT_EQ(p.status, 200) << p.body;
  EXPECT_EQ(p.json()["state"], "paused");
  json paused = wait_for_job(http, id, [](const json& j) { return !j["checkpoints"].empty(); },
                             std::chrono::seconds(20));
  ASSERT_FALSE(paused["checkpoints"].empty()) << "a pause checkpoints";
  const double at = paused["checkpoints"].back()["strain"].get<double>();
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  json still = http.get("/v1/jobs/" + id).json();
  EXPECT_EQ(still["state"], "paused");
  EXPECT_EQ(still["progress"]["strain"].get<double>(), at);  // where it will resume
  EXPECT_EQ(rows_of(http.get("/v1/jobs/" + id + "/timeseries").json()).back()[0], at);
  EXPECT_EQ(http.post("/v1/jobs/" + id + "/pause", "").status, 409);
  EXPECT_EQ(http.post("/v1/jobs/" + id + "/extend", "{\"strain\":1}").status, 409);

  HttpReply r = http.post("/v1/jobs/" + id + "/resume", "");
  ASSERT_EQ(r.status, 200) << r.body;
  json done = wait_for_job(http, id, is_terminal, std::chrono::seconds(60));
  ASSERT_EQ(done["state"], "completed") << d.log();
  EXPECT_EQ(done["attempts"], 2);
  json ts = http.get("/v1/jobs/" + id + "/timeseries").json();
  expect_regular(ts, 0.25);
  EXPECT_LE(max_relative_difference(rows_of(ts), run_engine_directly(spec)), 1e-10);

  // Extend a completed run from its final checkpoint.
  EXPECT_EQ(http.post("/v1/jobs/" + id + "/extend", "{\"strain\":0.1}").status, 400);
  EXPECT_EQ(http.post("/v1/jobs/" + id + "/extend", "{\"strain\":\"x\"}").json()["field"],
            "strain");
  HttpReply e = http.post("/v1/jobs/" + id + "/extend", "{\"strain\":0.3}");
  ASSERT_EQ(e.status, 200) << e.body;
  EXPECT_EQ(e.json()["state"], "queued");
  json extended = wait_for_job(http, id, is_terminal, std::chrono::seconds(60));
  ASSERT_EQ(extended["state"], "completed") << d.log();
  EXPECT_DOUBLE_EQ(extended["progress"]["target_strain"].get<double>(), 0.3);
  expect_regular(http.get("/v1/jobs/" + id + "/timeseries").json(), 0.3);

  // Cancel: a running job stops, a second cancel conflicts, unknown ids are 404.
  const std::string c = submit(http, small_spec(2.0, 1.0, 60, 12));
  json running = wait_for_job(http, c, [](const json& j) { return j["state"] == "running"; },
                                    std::chrono::seconds(30), std::chrono::milliseconds(10));
  ASSERT_EQ(running["state"], "running") << running.dump() << d.log();
  HttpReply cancel = http.post("/v1/jobs/" + c + "/cancel", "");
  ASSERT_EQ(cancel.status, 200);
  EXPECT_EQ(cancel.json()["state"], "cancelled");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  json cj = http.get("/v1/jobs/" + c).json();
  EXPECT_EQ(cj["state"], "cancelled");
  EXPECT_TRUE(cj["finished_at"].is_string());
  EXPECT_EQ(http.post("/v1/jobs/" + c + "/cancel", "").status, 409);
  EXPECT_EQ(http.post("/v1/jobs/j-777777/cancel", "").status, 404);
  EXPECT_EQ(http.get("/healthz").json()["running"], 0);
}

// Reads an event stream to its end; returns (event, data) pairs. Sets `opened` on the first
// bytes.
std::vector<std::pair<std::string, std::string>> read_events(int port, const std::string& path,
                                                             std::atomic<bool>* opened,
                                                             int* status) {
  std::vector<std::pair<std::string, std::string>> events;
  httplib::Client cli("127.0.0.1", port);
  cli.set_read_timeout(30, 0);
  std::string buf;
  auto res = cli.Get(path, [&](const char* data, size_t n) {
    if (opened) *opened = true;
    buf.append(data, n);
    std::size_t end;
    while ((end = buf.find("\n\n")) != std::string::npos) {
      std::string frame = buf.substr(0, end);
      buf.erase(0, end + 2);
      const auto nl = frame.find('\n');
      if (frame.rfind("event: ", 0) == 0 && nl != std::string::npos)
        events.emplace_back(frame.substr(7, nl - 7), frame.substr(nl + 7));
    }
    return true;
  });
  if (status) *status = res ? res->status : 0;
  return events;
}

TEST(ControlE2E, ServerSentEventsAndTheirBound) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--max-watchers", "1", "--workers", "2"});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  // A long run holds the only watcher slot until it is cancelled.
  const std::string slow = submit(http, small_spec(5.0, 10.0, 60, 21));
  std::atomic<bool> opened{false};
  std::vector<std::pair<std::string, std::string>> events;
  std::thread watcher([&] { events = read_events(d.port(), "/v1/jobs/" + slow + "/events", &opened, nullptr); });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!opened && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  if (!opened) {
    http.post("/v1/jobs/" + slow + "/cancel", "");
    watcher.join();
    FAIL() << "no event stream opened";
  }
  HttpReply refused = http.get("/v1/jobs/" + slow + "/events");
  EXPECT_EQ(refused.status, 503);
  EXPECT_EQ(refused.content_type, "application/problem+json");
  EXPECT_EQ(http.get("/v1/jobs/" + slow).status, 200);  // ordinary requests still served
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // a few progress events
  EXPECT_EQ(http.post("/v1/jobs/" + slow + "/cancel", "").status, 200);
  watcher.join();
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events.front().first, "progress");
  EXPECT_EQ(json::parse(events.front().second)["id"], slow);
  EXPECT_EQ(events.back().first, "end");
  EXPECT_EQ(json::parse(events.back().second)["state"], "cancelled");
  EXPECT_EQ(http.get("/v1/jobs/j-999999/events").status, 404);

  // The slot is free again (released once the first stream has been torn down), and a run
  // followed from its submission ends with a "completed" end event.
  const std::string quick = submit(http, small_spec(0.05, 1.0, 60, 22));
  int status = 503;
  std::vector<std::pair<std::string, std::string>> followed;
  for (int i = 0; i < 40 && status == 503; ++i) {
    followed = read_events(d.port(), "/v1/jobs/" + quick + "/events", nullptr, &status);
    if (status == 503) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(status, 200);
  ASSERT_GE(followed.size(), 2u);
  EXPECT_EQ(followed.front().first, "progress");
  EXPECT_EQ(followed.back().first, "end");
  EXPECT_EQ(json::parse(followed.back().second)["state"], "completed");
}

TEST(ControlE2E, TwoWorkersWithAPollingClientNeverSeeAnError) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--workers", "2", "--progress-interval", "0.05"});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  std::vector<std::string> ids;
  for (int i = 0; i < 4; ++i) ids.push_back(submit(http, small_spec(0.12, 0.03, 60, 30 + i)));
  std::atomic<bool> stop{false};
  std::atomic<int> requests{0};
  std::vector<std::string> failures;
  std::thread poller([&] {
    Http mine(d.port());
    while (!stop) {
      for (const auto& id : ids) {
        const std::vector<std::string> paths = {
            "/v1/jobs/" + id, "/v1/jobs/" + id + "/timeseries?columns=eta_r", "/v1/jobs"};
        for (const std::string& path : paths) {
          HttpReply r = mine.get(path);
          ++requests;
          if (r.status != 200) failures.push_back(path + " -> " + std::to_string(r.status) + " " + r.body);
        }
      }
    }
  });
  for (const auto& id : ids) {
    json j = wait_for_job(http, id, is_terminal, std::chrono::seconds(120));
    EXPECT_EQ(j["state"], "completed") << j.dump();
  }
  stop = true;
  poller.join();
  EXPECT_TRUE(failures.empty()) << failures.size() << " failures, first: " << failures.front();
  EXPECT_GT(requests.load(), 50);
  const std::string log = d.log();
  EXPECT_EQ(log.find("database is locked"), std::string::npos) << log;
  EXPECT_EQ(log.find("failed"), std::string::npos) << log;
}

// A pause is answered at once while the worker runs on to its next output point (up to the
// driver's stop grace) and writes the pause's checkpoint. A resume at once, with a second worker
// idle, used to let that worker claim the job while the first still ran it: the two wrote the
// same time series (rows 0.2, 0.38, 0.22, 0.4, or 0.24 twice). A job has one worker at a time:
// the rows are the every_strain grid with no gap or duplicate, bit for bit those of an
// uninterrupted run. Three pauses, each at a different strain, in one run.
TEST(ControlE2E, ResumeAtOnceAfterPauseNeverRunsTheJobTwice) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--workers", "2"});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  json spec = small_spec(0.8, 0.1, 60, 3);
  spec["output"]["every_strain"] = 0.02;
  const std::string id = submit(http, spec);
  ASSERT_FALSE(id.empty());
  for (double at : {0.15, 0.35, 0.55}) {
    json running = wait_for_job(
        http, id,
        [at](const json& j) {
          return is_terminal(j) ||
                 (j["state"] == "running" && j["progress"]["strain"].get<double>() > at);
        },
        std::chrono::seconds(60), std::chrono::milliseconds(5));
    ASSERT_EQ(running["state"], "running") << running.dump() << d.log();
    HttpReply p = http.post("/v1/jobs/" + id + "/pause", "");
    ASSERT_EQ(p.status, 200) << p.body;
    EXPECT_EQ(p.json()["state"], "paused");  // the reply's contract: paused at once
    HttpReply r = http.post("/v1/jobs/" + id + "/resume", "");
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(r.json()["state"], "queued");
  }
  json done = wait_for_job(http, id, is_terminal, std::chrono::seconds(120));
  ASSERT_EQ(done["state"], "completed") << done.dump() << d.log();
  const auto rows = rows_of(http.get("/v1/jobs/" + id + "/timeseries").json());
  // The same spec run by the same daemon without a pause: the reference to the last bit (the
  // engine run inside this test agrees with the daemon's to round-off only, hence the 1e-10
  // of the tests above).
  const std::string ref = submit(http, spec);
  json ref_done = wait_for_job(http, ref, is_terminal, std::chrono::seconds(120));
  ASSERT_EQ(ref_done["state"], "completed") << ref_done.dump() << d.log();
  EXPECT_EQ(ref_done["attempts"], 1);
  const auto expected = rows_of(http.get("/v1/jobs/" + ref + "/timeseries").json());
  const double every = 0.02;
  ASSERT_FALSE(expected.empty());
  const double first = expected.front()[0];  // the grid's first row (strain 0 or every)
  for (std::size_t i = 0; i < rows.size(); ++i)
    ASSERT_NEAR(rows[i][0], first + every * static_cast<double>(i), 1e-9)
        << "row " << i << ": a gap, a duplicate or an interleaved row\n" << d.log();
  ASSERT_NEAR(rows.back()[0], 0.8, 1e-9);
  ASSERT_EQ(rows.size(), expected.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), expected[i].size());
    for (std::size_t c = 0; c < rows[i].size(); ++c)
      EXPECT_TRUE(same_bits(rows[i][c], expected[i][c]))
          << "row " << i << " column " << engine_columns()[c] << ": " << rows[i][c] << " vs "
          << expected[i][c] << " of the uninterrupted run";
  }
}

}  // namespace
}  // namespace lfdem::testing
