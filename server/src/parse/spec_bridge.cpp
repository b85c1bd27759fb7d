// Submitted bodies and stored specs through lfdem_spec. Every spec error arrives as the
// engine's lfdem::Error value and becomes a Problem here, at the server's edge, in one place
// (spec_problem).
#include "lfdem/server/spec_bridge.hpp"

#include <filesystem>
#include <limits>


namespace lfdem::server {
namespace {

using nlohmann::json;

// --config-root: written once by set_configuration_root before any request thread starts.
std::string& configuration_root_storage() {
  static std::string root;
  return root;
}

SpecParseOptions daemon_options() {
  SpecParseOptions o;
  o.extra_top_level_keys = {"name", "priority"};
  o.restrict_files = true;
  o.file_root = configuration_root_storage();
  return o;
}

}  // namespace

void set_configuration_root(const std::string& dir) { configuration_root_storage() = dir; }
const std::string& configuration_root() { return configuration_root_storage(); }

Problem spec_problem(const Error& e) {
  // A spec's errors are its own (kInvalidArgument); any other code is a fault of the daemon.
  if (e.code != ErrorCode::kInvalidArgument) return Problem::internal(e.message());
  return Problem::bad_request(e.message(), e.field.empty() ? "spec" : e.field);
}

Outcome<Submission> check_submission(const json& body) {
  if (!body.is_object()) return Problem::bad_request("the body must be a JSON object", "spec");
  Submission sub;
  if (body.contains("name")) {
    if (!body["name"].is_string()) return Problem::bad_request("name must be a string", "name");
    sub.name = body["name"].get<std::string>();
    if (sub.name.size() > 200)
      return Problem::bad_request("name must be at most 200 characters", "name");
  }
  if (body.contains("priority")) {
    const json& p = body["priority"];
    if (!p.is_number_integer() || p.get<long long>() < -1000000 || p.get<long long>() > 1000000)
      return Problem::bad_request("priority must be an integer in [-1000000, 1000000]",
                                  "priority");
    sub.priority = static_cast<int>(p.get<long long>());
  }
  auto conf = body.find("configuration");
  if (conf != body.end() && conf->is_object() && !configuration_root().empty()) {
    auto file = conf->find("file");
    if (file != conf->end() && file->is_string() &&
        std::filesystem::path(file->get<std::string>()).is_relative())
      return Problem::bad_request(
          "configuration.file must be an absolute path when submitted to the daemon "
          "(or send the file's content as configuration.inline, as lfdemctl submit does)",
          "configuration.file");
  }
  auto parsed = parse_run_spec(body, daemon_options());
  if (!parsed.ok()) return spec_problem(parsed.error());
  sub.spec_text = parsed->canonical.dump();
  sub.target_strain = parsed->run.target_strain;
  sub.warnings = spec_warnings(*parsed);
  const ConfigurationSource& src = parsed->configuration;
  if (src.kind == ConfigurationSource::Kind::FromJob) {
    sub.from_job = src.from_job;
    sub.from_strain = src.from_strain;
  }
  if (src.kind == ConfigurationSource::Kind::Inline) sub.inline_configuration = src.inline_text;
  return sub;
}

Outcome<std::string> pin_from_strain(const std::string& spec_text, double strain) {
  json doc = json::parse(spec_text, nullptr, false);
  if (doc.is_discarded() || !doc.contains("configuration"))
    return Problem::internal("pin_from_strain: not a stored spec");
  doc["configuration"]["from_strain"] = strain;
  auto parsed = parse_run_spec(doc, daemon_options());
  if (!parsed.ok()) return spec_problem(parsed.error());
  return parsed->canonical.dump();
}

double stored_discard_strain(const std::string& spec_text) {
  auto parsed = parse_run_spec_text(spec_text, daemon_options());
  return parsed.ok() ? parsed->discard_strain : kDefaultDiscardStrain;
}

Outcome<RunSpec> parse_stored_spec(const std::string& spec_text) {
  auto parsed = parse_run_spec_text(spec_text, daemon_options());
  if (!parsed.ok()) return spec_problem(parsed.error());
  return std::move(*parsed);
}

Outcome<ParticleSource> particle_source(const std::string& spec_text) {
  auto parsed = parse_run_spec_text(spec_text, daemon_options());
  if (!parsed.ok()) return spec_problem(parsed.error());
  ParticleSource src;
  if (parsed->configuration.kind == ConfigurationSource::Kind::FromJob) {
    src.from_job = parsed->configuration.from_job;
    return src;
  }
  auto radii = configuration_radii(*parsed);
  if (!radii.ok()) return spec_problem(radii.error());
  src.radii = std::move(*radii);
  return src;
}

}  // namespace lfdem::server
