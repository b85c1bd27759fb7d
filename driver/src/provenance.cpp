// Provenance of a run's files (provenance.hpp).
#include "lfdem/driver/provenance.hpp"

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <nlohmann/json.hpp>

namespace lfdem::driver {

store::FileAttributes Provenance::attributes() const {
  const std::string* values[] = {&code_version, &job_id,     &spec_hash,  &host,
                                 &executor,     &started_at, &finished_at};
  store::FileAttributes out;
  std::size_t i = 0;
  for (const char* name : store::kProvenanceNames) out.emplace_back(name, *values[i++]);
  return out;
}

std::string Provenance::json_text() const {
  nlohmann::ordered_json doc;
  for (const auto& [name, value] : attributes()) doc[name] = value;
  return doc.dump(2) + "\n";
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "unknown";
  return buf;
}

}  // namespace lfdem::driver
