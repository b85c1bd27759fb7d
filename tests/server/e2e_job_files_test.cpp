// End-to-end checks of issue 14's job-service half against a real daemon on
// loopback: extend validates the spec it makes as a submission's is; the files
// route serves only files the store wrote or recorded, never through a symlink
// and never a FIFO; and a full disk (a real tmpfs of a few MiB, root only) is a
// 507 for new work, a degraded /healthz, a claim loop that backs off, and no
// job left running without a worker.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <httplib.h>

#include "harness.hpp"
#include "lfdem/store/file_attributes.hpp"
#include "lfdem/store/snapshot_file.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json completed_job(Http &http, DaemonProcess &d, double strain,
                   std::string &id) {
  id = submit(http, small_spec(strain, strain, 40, 5));
  if (id.empty())
    return json();
  return wait_for_job(http, id, is_terminal, std::chrono::seconds(60));
}

TEST(JobFilesE2E, ExtendPastTheSpecsBoundsIsA400AndChangesNothing) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  std::string id;
  json done = completed_job(http, d, 0.02, id);
  ASSERT_EQ(done["state"], "completed") << done.dump() << d.log();

  HttpReply r = http.post("/v1/jobs/" + id + "/extend", R"({"strain": 1e300})");
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_EQ(r.json()["field"], "strain") << r.body;
  json after = http.get("/v1/jobs/" + id).json();
  EXPECT_EQ(after["state"], "completed") << "a refused extend changed the job";
  EXPECT_EQ(after["progress"]["target_strain"],
            done["progress"]["target_strain"]);
  EXPECT_EQ(after["spec"], done["spec"]);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(http.get("/v1/jobs/" + id).json()["state"], "completed") << d.log();
}

TEST(JobFilesE2E, SymlinksAndFifosInAJobDirectoryAreNeverServed) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  std::string id;
  json done = completed_job(http, d, 0.02, id);
  ASSERT_EQ(done["state"], "completed") << done.dump() << d.log();
  ASSERT_FALSE(done["checkpoints"].empty());
  const std::string ckpt = done["checkpoints"].back()["file"];
  const fs::path jd = fs::path(dir.file("data")) / "jobs" / id;
  ASSERT_EQ(http.get("/v1/jobs/" + id + "/files/results.h5").status, 200);
  ASSERT_EQ(http.get("/v1/jobs/" + id + "/files/" + ckpt).status, 200);

  // A name the store never recorded, even one that looks like a checkpoint:
  // 404.
  std::ofstream(dir.file("outside")) << "secret";
  fs::create_symlink(dir.file("outside"), jd / "ckpt-77777.0000.h5");
  HttpReply planted = http.get("/v1/jobs/" + id + "/files/ckpt-77777.0000.h5");
  EXPECT_EQ(planted.status, 404) << planted.body;
  EXPECT_EQ(planted.body.find("secret"), std::string::npos);

  // A recorded name replaced by a symlink (to a file outside, to the job
  // database): 403.
  fs::remove(jd / ckpt);
  fs::create_symlink(dir.file("outside"), jd / ckpt);
  HttpReply to_outside = http.get("/v1/jobs/" + id + "/files/" + ckpt);
  EXPECT_EQ(to_outside.status, 403) << to_outside.body;
  EXPECT_EQ(to_outside.body.find("secret"), std::string::npos);
  fs::remove(jd / "results.h5");
  fs::create_symlink("../../jobs.db", jd / "results.h5");
  HttpReply to_db = http.get("/v1/jobs/" + id + "/files/results.h5");
  EXPECT_EQ(to_db.status, 403) << to_db.body;
  EXPECT_EQ(to_db.body.find("SQLite"), std::string::npos);
  EXPECT_EQ(to_db.body.find(dir.path()), std::string::npos)
      << "an absolute path in " << to_db.body;

  // A FIFO would block the reading thread until a writer came: refused without
  // blocking, many times over (more than the request threads), and /healthz
  // still answers.
  fs::remove(jd / "results.h5");
  ASSERT_EQ(::mkfifo((jd / "results.h5").c_str(), 0600), 0);
  for (int i = 0; i < 80; ++i) {
    HttpReply fifo = http.get("/v1/jobs/" + id + "/files/results.h5");
    ASSERT_EQ(fifo.status, 403) << fifo.body;
  }
  EXPECT_EQ(http.get("/healthz").status, 200) << d.log();
}

// The strain column of an HDF5 results file as h5dump prints it (empty when
// h5dump cannot read the file).
std::string strain_dump(const std::string &path) {
  const std::string cmd =
      "h5dump -d /timeseries/strain -y -w 0 '" + path + "' 2>/dev/null";
  FILE *p = popen(cmd.c_str(), "r");
  if (!p)
    return "";
  std::string out;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0)
    out.append(buf, n);
  const int st = pclose(p);
  if (st != 0)
    return "";
  const auto data = out.find("DATA {");
  return data == std::string::npos ? "" : out.substr(data);
}

TEST(JobFilesE2E, AResultsFileWithFlippedBytesIsNeverServed) {
  if (std::system("h5dump --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "h5dump is not installed (hdf5-tools)";
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  std::string id;
  json done = completed_job(http, d, 0.05, id);
  ASSERT_EQ(done["state"], "completed") << done.dump() << d.log();
  const fs::path h5 = fs::path(dir.file("data")) / "jobs" / id / "results.h5";
  const std::string good = strain_dump(h5.string());
  ASSERT_FALSE(good.empty()) << "h5dump cannot read the job's results.h5";

  // Flip every byte of the file past its superblock: the metadata and the
  // data of the datasets.
  std::string bytes;
  {
    std::ifstream in(h5, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(bytes.size(), 4096u);
  for (std::size_t i = 96; i < bytes.size(); ++i)
    bytes[i] = static_cast<char>(~bytes[i]);
  { std::ofstream(h5, std::ios::binary | std::ios::trunc) << bytes; }
  ASSERT_TRUE(strain_dump(h5.string()).empty())
      << "the flipped file still reads: the test corrupts nothing";

  HttpReply r = http.get("/v1/jobs/" + id + "/files/results.h5");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(r.body != bytes) << "the flipped bytes were served";
  const std::string served = dir.file("served.h5");
  { std::ofstream(served, std::ios::binary) << r.body; }
  EXPECT_EQ(strain_dump(served), good)
      << "the served results.h5 does not hold the job's rows";
  // A range of it is of the same copy.
  httplib::Client raw("127.0.0.1", d.port());
  auto part = raw.Get("/v1/jobs/" + id + "/files/results.h5",
                      {{"Range", "bytes=0-99"}});
  ASSERT_TRUE(part);
  EXPECT_EQ(part->status, 206);
  EXPECT_TRUE(part->body == r.body.substr(0, 100));
  EXPECT_EQ(http.get("/healthz").status, 200) << d.log();
}

// snapshots.h5 downloads as results.h5 does (issue 18: it was a 404): a copy made from
// snapshots.log, linked from the job and listed by /result, holding every frame the
// snapshot routes serve and the provenance of the file on disk; flipped bytes on disk are
// never sent. The results.h5 copy carries the provenance too (it had only the spec).
TEST(JobFilesE2E, SnapshotsH5IsServedAsACopyFromItsLogWithItsProvenance) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  json spec = small_spec(0.1, 0.1, 40, 5);
  spec["output"]["snapshot_every_strain"] = 0.02;
  const std::string id = submit(http, spec);
  ASSERT_FALSE(id.empty());
  const json done = wait_for_job(http, id, is_terminal, std::chrono::seconds(60));
  ASSERT_EQ(done["state"], "completed") << done.dump() << d.log();
  const std::string href = "/v1/jobs/" + id + "/files/snapshots.h5";
  EXPECT_EQ(done["links"]["snapshots_file"], href);
  bool listed = false;
  const json files = http.get("/v1/jobs/" + id + "/result").json()["links"]["files"];
  for (const auto &f : files) listed = listed || (f["name"] == "snapshots.h5" && f["href"] == href);
  EXPECT_TRUE(listed) << "/result does not list snapshots.h5: " << files.dump();

  const fs::path jd = fs::path(dir.file("data")) / "jobs" / id;
  const json frames = http.get("/v1/jobs/" + id + "/snapshots").json()["snapshots"];
  ASSERT_EQ(frames.size(), 6u) << frames.dump();  // strain 0, 0.02, ..., 0.1
  auto check_copy = [&](const std::string &body, const std::string &what) {
    const std::string served = dir.file("served-snapshots.h5");
    { std::ofstream(served, std::ios::binary | std::ios::trunc) << body; }
    auto count = store::count_h5_snapshots(served);
    ASSERT_TRUE(count.ok()) << what << ": " << count.status().message();
    ASSERT_EQ(*count, frames.size()) << what;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      auto f = store::read_h5_snapshot(served, k);
      ASSERT_TRUE(f.ok()) << what << " frame " << k << ": " << f.status().message();
      EXPECT_EQ(f->strain, frames[k]["strain"].get<double>()) << what << " frame " << k;
      const json j = http.get("/v1/jobs/" + id + "/snapshots/" + std::to_string(k)).json();
      ASSERT_EQ(f->particles(), j["particles"]["position"].size());
      for (std::size_t i = 0; i < f->particles(); ++i)
        for (int c = 0; c < 3; ++c)
          EXPECT_EQ(f->position[3 * i + c], j["particles"]["position"][i][c].get<double>());
    }
    auto prov = store::read_provenance(served);
    ASSERT_TRUE(prov.ok()) << prov.status().message();
    auto own = store::read_provenance((jd / "snapshots.h5").string());
    ASSERT_TRUE(own.ok());
    EXPECT_EQ(*prov, *own) << what << ": the copy's provenance differs from the file's";
  };
  HttpReply r = http.get(href);
  ASSERT_EQ(r.status, 200) << r.body;
  check_copy(r.body, "served");
  auto own = store::read_provenance((jd / "snapshots.h5").string());
  ASSERT_TRUE(own.ok());
  ASSERT_EQ(own->size(), 7u);
  EXPECT_EQ(own->at(1), (std::pair<std::string, std::string>{"job_id", id}));

  // Flipped bytes on disk past the superblock: the copy from the log is served all the same.
  std::string bytes;
  {
    std::ifstream in(jd / "snapshots.h5", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string kept = bytes;
  for (std::size_t i = 96; i < bytes.size(); ++i)
    bytes[i] = static_cast<char>(~bytes[i]);
  { std::ofstream(jd / "snapshots.h5", std::ios::binary | std::ios::trunc) << bytes; }
  HttpReply flipped = http.get(href);
  ASSERT_EQ(flipped.status, 200) << flipped.body;
  EXPECT_TRUE(flipped.body != bytes) << "the flipped bytes were served";
  { std::ofstream(jd / "snapshots.h5", std::ios::binary | std::ios::trunc) << kept; }
  check_copy(flipped.body, "served with flipped bytes on disk");

  // results.h5's copy: the provenance of the file on disk, not only its spec.
  HttpReply res = http.get("/v1/jobs/" + id + "/files/results.h5");
  ASSERT_EQ(res.status, 200);
  { std::ofstream(dir.file("served-results.h5"), std::ios::binary) << res.body; }
  auto res_prov = store::read_provenance(dir.file("served-results.h5"));
  auto res_own = store::read_provenance((jd / "results.h5").string());
  ASSERT_TRUE(res_prov.ok() && res_own.ok());
  EXPECT_EQ(res_own->size(), 7u);
  EXPECT_EQ(*res_prov, *res_own) << "the results.h5 copy lost its provenance";

  // A job without snapshots has no snapshots.h5 to serve.
  json none = small_spec(0.02, 0.02, 40, 6);
  none["output"]["snapshot_every_strain"] = 0;
  const std::string plain = submit(http, none);
  ASSERT_EQ(wait_for_job(http, plain, is_terminal, std::chrono::seconds(60))["state"], "completed");
  HttpReply missing = http.get("/v1/jobs/" + plain + "/files/snapshots.h5");
  EXPECT_EQ(missing.status, 404) << missing.body;
}

TEST(JobFilesE2E, ProblemsShowPathsBelowTheDataDirectoryOnly) {
  // A job directory left in the way of the next id is refused (409); the
  // reason names it below the data directory, never with its absolute path.
  TempDir dir;
  const std::string data = fs::absolute(dir.file("data")).string();
  DaemonProcess d(data);
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  fs::create_directories(fs::path(data) / "jobs" / "j-000001");
  HttpReply r = http.post("/v1/jobs", small_spec(0.02, 0.02, 40, 5).dump());
  EXPECT_EQ(r.status, 409) << r.body;
  EXPECT_EQ(r.body.find(data), std::string::npos) << r.body;
  EXPECT_NE(r.body.find("jobs/j-000001"), std::string::npos) << r.body;
  EXPECT_TRUE(r.json().is_object()) << "the rewritten reply is not whole: " << r.body;
}

// A tmpfs of `size` mounted at `dir` for the test's life (root only: CI runs as
// root).
class SmallDisk {
public:
  SmallDisk(const std::string &dir, const char *size) : dir_(dir) {
    fs::create_directories(dir);
    const std::string opts = std::string("size=") + size + ",mode=0700";
    mounted_ = ::getuid() == 0 &&
               ::mount("tmpfs", dir.c_str(), "tmpfs", 0, opts.c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted_)
      ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  // Writes a filler file until the filesystem refuses (ENOSPC).
  void fill() {
    std::FILE *f = std::fopen((dir_ + "/filler").c_str(), "wb");
    if (!f)
      return;
    std::string block(4096, 'x');
    while (std::fwrite(block.data(), 1, block.size(), f) == block.size() &&
           std::fflush(f) == 0) {
    }
    std::fclose(f);
  }
  void free_space() { fs::remove(dir_ + "/filler"); }

private:
  std::string dir_;
  bool mounted_ = false;
};

int count_of(const std::string &text, const std::string &what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos;
       at = text.find(what, at + 1))
    ++n;
  return n;
}

TEST(JobFilesE2E, AFullDiskIsA507ADegradedHealthzAndNoOrphanedJob) {
  TempDir dir;
  SmallDisk disk(dir.file("disk"), "4m");
  if (!disk.mounted())
    GTEST_SKIP() << "needs root to mount a small tmpfs";
  DaemonProcess d(dir.file("disk") + "/data");
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  json spec = small_spec(50.0, 0.02, 40,
                         9); // long, checkpointing often: it writes all along
  const std::string id = submit(http, spec);
  ASSERT_FALSE(id.empty());
  json running = wait_for_job(
      http, id,
      [](const json &j) {
        return j["progress"]["strain"].get<double>() > 0.03;
      },
      std::chrono::seconds(30));
  ASSERT_EQ(running["state"], "running") << running.dump() << d.log();

  disk.fill();
  HttpReply health = http.get("/healthz");
  EXPECT_EQ(health.status, 503) << health.body;
  EXPECT_EQ(health.json()["status"], "degraded") << health.body;
  EXPECT_EQ(health.json()["disk"]["state"], "full") << health.body;
  HttpReply post = http.post_json("/v1/jobs", small_spec(0.02));
  EXPECT_EQ(post.status, 507) << post.body;
  EXPECT_NE(post.json()["detail"].get<std::string>().find("full"),
            std::string::npos)
      << post.body;
  // The run meets ENOSPC; the claim loop then fails and must back off (it used
  // to log four lines a second).
  const std::string before = d.log();
  std::this_thread::sleep_for(std::chrono::seconds(6));
  const std::string during = d.log().substr(before.size());
  EXPECT_LE(count_of(during, "claim failed"), 6) << during;

  disk.free_space();
  EXPECT_EQ(http.get("/healthz").status, 200);
  // The job is not left running with no worker: it fails with its reason or is
  // queued again and resumes (it is then seen to advance, or to end).
  const double at_fill = running["progress"]["strain"].get<double>();
  auto moved_on = [&](const json &j) {
    return is_terminal(j) || j["state"] == "queued" ||
           j["progress"]["strain"].get<double>() > at_fill + 0.2;
  };
  json later = wait_for_job(http, id, moved_on, std::chrono::seconds(90));
  EXPECT_TRUE(moved_on(later))
      << "left running with no worker: " << later.dump() << d.log();
  if (later["state"] == "failed")
    EXPECT_FALSE(later["error"].is_null()) << later.dump();
  EXPECT_NE(later["state"], "cancelled");
  EXPECT_EQ(d.signal_and_wait(SIGTERM), 0) << d.log();
}

} // namespace
} // namespace lfdem::testing
