// lfdemctl's reading of the generated contract (contract.hpp).
#include "contract.hpp"

#include "api.hpp"

namespace lfdemctl {
namespace {

using nlohmann::json;

// The state's entry of the contract's job_states, or nullptr.
const json* state_entry(const std::string& state) {
  for (const json& s : contract_document()["job_states"])
    if (s["name"] == state) return &s;
  return nullptr;
}

void fill(std::string& path, const std::string& key, const std::string& value) {
  const std::size_t at = path.find(key);
  if (at != std::string::npos) path.replace(at, key.size(), url_encode(value));
}

}  // namespace

const json& contract_document() {
  static const json doc = json::parse(contract::kJson);
  return doc;
}

std::string route_path(const char* path_template, const std::string& id, const std::string& name) {
  std::string path = path_template;
  fill(path, "{id}", id);
  const std::size_t open = path.find('{'), close = path.find('}', open);
  if (open != std::string::npos && close != std::string::npos)
    path.replace(open, close - open + 1, url_encode(name));
  return path;
}

bool follower_stops(const std::string& state) {
  const json* s = state_entry(state);
  return s && s->value("follower_stops", false);
}

bool stopped_ok(const std::string& state) {
  const json* s = state_entry(state);
  return s && s->value("follow", "") == "stop_ok";
}

}  // namespace lfdemctl
