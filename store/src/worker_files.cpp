// spec.json, status.json and the directory scan of checkpoints (worker_files.hpp).
#include "lfdem/store/worker_files.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "lfdem/store/checksum.hpp"

namespace lfdem::store {

namespace {

// An integer within T's range. nlohmann's get<T> converts 1e99 or -1e30 to an integer type
// with undefined behaviour and wraps -1 into an unsigned one; a damaged file must not do either.
template <class T>
T integer_of(const nlohmann::json& v) {
  using L = std::numeric_limits<T>;
  if (v.is_number_unsigned()) {
    const std::uint64_t u = v.get<std::uint64_t>();
    if (u <= static_cast<std::uint64_t>(L::max())) return static_cast<T>(u);
  } else if (v.is_number_integer()) {
    const std::int64_t i = v.get<std::int64_t>();
    if (i >= static_cast<std::int64_t>(L::min()) &&
        (i < 0 || static_cast<std::uint64_t>(i) <= static_cast<std::uint64_t>(L::max())))
      return static_cast<T>(i);
  }
  throw std::invalid_argument("must be an integer in [" + std::to_string(L::min()) + ", " +
                              std::to_string(L::max()) + "], got " + v.dump().substr(0, 40));
}

}  // namespace

const std::vector<std::string>& worker_states() {
  static const std::vector<std::string> kStates = {"running", "completed", "failed",
                                                   "checkpointed"};
  return kStates;
}

Status write_job_spec(Env& env, const std::string& job_dir, const std::string& spec) {
  if (Status s = env.create_dirs(job_dir); !s.ok()) return s;
  return env.write_file_atomic(join_path(job_dir, kSpecFileName), spec);
}

namespace {

// Largest spec.json: a spec with an inline configuration (at most 64 MiB, the daemon's bound)
// and room for the rest. Largest status.json: a few hundred bytes are written; 64 KiB is ample.
constexpr std::uint64_t kMaxSpecFileBytes = 80ull << 20;
constexpr std::uint64_t kMaxStatusFileBytes = 64ull << 10;

// Reads a file of the job directory (written on a compute node, so not trusted) only if it is
// a regular file of at most max_bytes.
Result<std::string> read_bounded(Env& env, const std::string& path, std::uint64_t max_bytes) {
  auto size = env.file_size(path);
  if (!size.ok()) return size.status();
  if (*size > max_bytes)
    return Status::corruption(path + ": " + std::to_string(*size) + " bytes, more than the " +
                              std::to_string(max_bytes) + " such a file may have");
  return env.read_file(path);
}

}  // namespace

Result<std::string> read_job_spec(Env& env, const std::string& job_dir) {
  return read_bounded(env, join_path(job_dir, kSpecFileName), kMaxSpecFileBytes);
}

Status write_worker_status(Env& env, const std::string& job_dir, WorkerStatus st) {
  st.updated_at = format_utc(env.now());
  nlohmann::json j = {{"state", st.state},
                      {"reason", st.reason},
                      {"strain", st.strain},
                      {"target_strain", st.target_strain},
                      {"eta_r", st.eta_r ? nlohmann::json(*st.eta_r) : nlohmann::json()},
                      {"wall_seconds", st.wall_seconds},
                      {"steps_per_second", st.steps_per_second},
                      {"rows", st.rows},
                      {"checkpoint", st.checkpoint},
                      {"slurm_job_id", st.slurm_job_id},
                      {"restart_count", st.restart_count},
                      {"pid", st.pid},
                      {"host", st.host},
                      {"updated_at", st.updated_at}};
  return env.write_file_atomic(join_path(job_dir, kStatusFileName), j.dump() + "\n");
}

Result<WorkerStatus> read_worker_status(Env& env, const std::string& job_dir) {
  const std::string path = join_path(job_dir, kStatusFileName);
  if (!env.file_exists(path)) return Status::not_found(path + " does not exist");
  auto text = read_bounded(env, path, kMaxStatusFileBytes);
  if (!text.ok()) return text.status();
  return parse_worker_status(text.value(), path);
}

Result<WorkerStatus> parse_worker_status(const std::string& text, const std::string& path) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (!j.is_object()) return Status::corruption(path + ": not a JSON object");
  WorkerStatus st;
  std::string field;
  try {
    field = "state";
    st.state = j.at("state").get<std::string>();
    bool known = false;
    for (const auto& s : worker_states()) known = known || s == st.state;
    if (!known) return Status::corruption(path + ": state: unknown value '" + st.state + "'");
    field = "reason";
    st.reason = j.at("reason").get<std::string>();
    field = "strain";
    st.strain = j.at("strain").get<double>();
    field = "target_strain";
    st.target_strain = j.at("target_strain").get<double>();
    field = "eta_r";
    if (!j.at("eta_r").is_null()) st.eta_r = j.at("eta_r").get<double>();
    field = "wall_seconds";
    st.wall_seconds = j.at("wall_seconds").get<double>();
    field = "steps_per_second";
    st.steps_per_second = j.at("steps_per_second").get<double>();
    field = "rows";
    st.rows = integer_of<std::uint64_t>(j.at("rows"));
    field = "checkpoint";
    st.checkpoint = j.at("checkpoint").get<std::string>();
    field = "slurm_job_id";
    st.slurm_job_id = j.at("slurm_job_id").get<std::string>();
    field = "restart_count";
    st.restart_count = integer_of<int>(j.at("restart_count"));
    field = "pid";
    st.pid = integer_of<long>(j.at("pid"));
    field = "host";
    st.host = j.at("host").get<std::string>();
    field = "updated_at";
    st.updated_at = j.at("updated_at").get<std::string>();
  } catch (const std::exception& e) {
    return Status::corruption(path + ": " + field + ": " + e.what());
  }
  return st;
}

Status remove_worker_status(Env& env, const std::string& job_dir) {
  return env.remove_file(join_path(job_dir, kStatusFileName));
}

Result<std::vector<CheckpointRecord>> scan_checkpoints(Env& env, const std::string& job_dir,
                                                       const std::string& job_id) {
  std::vector<CheckpointRecord> out;
  if (!env.file_exists(job_dir)) return out;
  auto names = env.list_dir(job_dir);
  if (!names.ok()) return names.status();
  for (const std::string& name : names.value()) {
    // ckpt-<strain %010.4f>.h5 exactly; "ckpt-....h5.tmp" and the like are not committed.
    if (name.size() < 9 || name.rfind("ckpt-", 0) != 0 ||
        name.compare(name.size() - 3, 3, ".h5") != 0)
      continue;
    const std::string number = name.substr(5, name.size() - 8);
    char* end = nullptr;
    const double strain = std::strtod(number.c_str(), &end);
    if (number.empty() || end != number.c_str() + number.size()) continue;
    auto bytes = env.read_file(join_path(job_dir, name));
    if (!bytes.ok()) return bytes.status();
    CheckpointRecord rec;
    rec.job_id = job_id;
    rec.strain = strain;
    rec.file = name;
    rec.bytes = bytes->size();
    rec.checksum = fnv1a64_hex(bytes.value());
    out.push_back(std::move(rec));
  }
  std::sort(out.begin(), out.end(),
            [](const CheckpointRecord& a, const CheckpointRecord& b) { return a.strain < b.strain; });
  return out;
}

}  // namespace lfdem::store
