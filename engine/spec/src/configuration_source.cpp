// The spec's "configuration": which source (generate, file, inline, from_job), the rules on a
// file path (SpecParseOptions::restrict_files), and building the configuration it describes.
// Nothing here quotes a configuration file's content in an error.
#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <filesystem>

#include "json_fields.hpp"
#include "spec_rows.hpp"
#include "lfdem/bounded_file.hpp"

namespace lfdem::spec_detail {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// configuration.from_job: the id as the daemon spells its job ids (the routes' pattern).
void parse_from_job(const Fields& conf, RunSpec& spec) {
  ConfigurationSource& src = spec.configuration;
  src.kind = ConfigurationSource::Kind::FromJob;
  const json& id = conf.at("from_job");
  if (!id.is_string() || id.get<std::string>().empty())
    fail(conf.field("from_job"), "must be a non-empty job id string (got " +
                                     (id.is_string() ? std::string("\"\"") : type_name(id)) + ")");
  const std::string text = id.get<std::string>();
  const bool charset_ok = std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
  if (!charset_ok || text.size() > 100)
    fail(conf.field("from_job"), "must be a job id of at most 100 letters, digits, '_', '.' or "
                                 "'-' (got " + id.dump() + ")");
  src.from_job = text;
  read_row(conf, spec_row("configuration.from_strain"), spec);
}

void parse_generate(const Fields& conf, RunSpec& spec) {
  spec.configuration.kind = ConfigurationSource::Kind::Generate;
  const Fields g(conf.at("generate"), "configuration.generate", section_keys("configuration.generate"));
  for (const SpecRow& row : spec_rows()) {
    if (row.section() == g.path()) read_row(g, row, spec);
  }
  if (const Status st = check(spec.configuration.generate); !st.ok()) throw SpecFailure{st.error()};
}

bool inside(const fs::path& path, const fs::path& root) {
  auto p = path.begin();
  for (auto r = root.begin(); r != root.end(); ++r, ++p) {
    if (r->empty()) continue;  // the empty element after a trailing '/'
    if (p == path.end() || *p != *r) return false;
  }
  return true;
}

// The absolute path configuration.file names, after the restriction of opts.
std::string resolve_file(const json& file, const SpecParseOptions& opts) {
  const std::string field = "configuration.file";
  if (opts.restrict_files && opts.file_root.empty())
    fail(field, "is not accepted here: this daemon opens no configuration paths (start it with "
                "--config-root DIR to allow files under DIR); send the file's content as "
                "configuration.inline instead (lfdemctl submit does)");
  if (!file.is_string() || file.get<std::string>().empty())
    fail(field, "must be a non-empty string path");
  fs::path path(file.get<std::string>());
  if (path.is_relative()) {
    std::error_code ec;
    const fs::path base = opts.base_dir.empty() ? fs::current_path(ec) : fs::path(opts.base_dir);
    path = base / path;
  }
  path = fs::absolute(path).lexically_normal();
  if (!opts.restrict_files) return path.string();
  // Follow symbolic links on both sides; a path that leaves the root, exists or not, gets the
  // same answer.
  std::error_code ec;
  const fs::path root = fs::weakly_canonical(fs::absolute(opts.file_root), ec);
  const fs::path real = ec ? fs::path() : fs::weakly_canonical(path, ec);
  if (ec || !inside(real, root))
    fail(field, "must name a file under the daemon's --config-root " + root.string());
  return real.string();
}

}  // namespace

void parse_configuration(const Fields& top, const SpecParseOptions& opts, RunSpec& spec) {
  if (!top.has("configuration")) fail("configuration", "is required");
  const Fields conf(top.at("configuration"), "configuration", section_keys("configuration"));
  const int sources =
      conf.has("generate") + conf.has("file") + conf.has("inline") + conf.has("from_job");
  if (sources != 1)
    fail("configuration", "must give exactly one of generate, file, inline or from_job");
  if (conf.has("from_strain") && !conf.has("from_job"))
    fail(conf.field("from_strain"), "is only allowed with configuration.from_job");
  ConfigurationSource& src = spec.configuration;
  if (conf.has("from_job")) return parse_from_job(conf, spec);
  if (conf.has("generate")) return parse_generate(conf, spec);
  if (conf.has("inline")) {
    const json& text = conf.at("inline");
    if (!text.is_string() || text.get<std::string>().empty())
      fail(conf.field("inline"), "must be a non-empty string: the configuration in the text "
                                 "format '# np1 np2 vf lx ly lz vf1 vf2 disp'");
    if (text.get_ref<const std::string&>().size() > kMaxConfigurationBytes)
      fail(conf.field("inline"), "is larger than " + std::to_string(kMaxConfigurationBytes) + " bytes");
    src.kind = ConfigurationSource::Kind::Inline;
    src.inline_text = text.get<std::string>();
  } else {
    src.kind = ConfigurationSource::Kind::File;
    src.file = resolve_file(conf.at("file"), opts);
  }
  // Read and check now, so that a spec that parses is a spec that can run.
  const Result<Configuration> c = build_configuration(spec);
  if (!c.ok()) throw SpecFailure{c.error()};
  src.loaded = std::make_shared<const Configuration>(std::move(*c));
}

}  // namespace lfdem::spec_detail

namespace lfdem {

Result<Configuration> build_configuration(const RunSpec& spec, const StopRequest& stop) {
  using Kind = ConfigurationSource::Kind;
  const ConfigurationSource& src = spec.configuration;
  const std::string field = src.kind == Kind::Generate ? "configuration.generate"
                            : src.kind == Kind::File   ? "configuration.file"
                            : src.kind == Kind::Inline ? "configuration.inline"
                                                       : "configuration.from_job";
  auto error = [&](const std::string& reason) { return Error::invalid(field, reason); };
  if (src.kind == Kind::FromJob)
    return error("names a job of the daemon (" + src.from_job +
                 "); only lfdemd, which holds the job store, can start from its final state");
  // The path is the caller's own input; what follows it is a line number and a reason only.
  const std::string where = src.kind == Kind::File ? src.file + ": " : std::string();
  if (src.loaded) return *src.loaded;
  if (src.kind == Kind::Generate) {
    Result<Configuration> made = generate_bidisperse(src.generate, stop);
    // A parameter's own error names its field; an interrupt stays an interrupt.
    if (made.ok() || made.error().code == ErrorCode::kInterrupted || !made.error().field.empty())
      return made;
    return error("failed: " + made.error().reason);
  }
  try {
    Configuration c;
    if (src.kind == Kind::File) {
      const BoundedRead file = read_bounded_regular_file(src.file, kMaxConfigurationBytes);
      if (!file.ok) return error(file.reason + ": " + src.file);
      c = read_text_configuration_string(file.content);
    } else {
      c = read_text_configuration_string(src.inline_text);
    }
    if (const std::string e = check_configuration(c); !e.empty()) return error("is not usable: " + where + e);
    return c;
  } catch (const std::exception& e) {
    return error("cannot be read: " + where + e.what());
  }
}

Result<std::vector<double>> configuration_radii(const RunSpec& spec) {
  const ConfigurationSource& src = spec.configuration;
  if (src.kind == ConfigurationSource::Kind::Generate) {
    // generate_bidisperse's layout: the small particles (radius 1) first, then the large ones.
    const GenerateParams& g = src.generate;
    const SpeciesCounts counts = species_counts(g);
    std::vector<double> radii(static_cast<std::size_t>(g.particles), g.size_ratio);
    std::fill(radii.begin(), radii.begin() + counts.small, 1.0);
    return radii;
  }
  Result<Configuration> c = build_configuration(spec);
  if (!c.ok()) return c.error();
  return std::move(c->radii);
}

}  // namespace lfdem
