// Reading a file's provenance (lfdem/store/file_attributes.hpp).
#include "lfdem/store/file_attributes.hpp"

#include <unistd.h>

#include <algorithm>

#include "h5_util.hpp"
#include "lfdem/store/checksum.hpp"
#include "lfdem/store/env.hpp"

namespace lfdem::store {

Result<FileAttributes> read_provenance(const std::string& path) {
  if (::access(path.c_str(), R_OK) != 0) return Status::not_found(path + ": no such file");
  h5::QuietErrors quiet;
  h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!f.valid()) return h5::error("open " + path, ErrorCode::kCorruption);
  FileAttributes out;
  for (const char* name : kProvenanceNames) {
    if (H5Aexists(f.get(), name) <= 0) continue;
    auto v = h5::read_attr_string(f.get(), name);
    if (!v.ok()) return v.status();
    out.emplace_back(name, std::move(*v));
  }
  return out;
}

namespace {

constexpr const char* kAttributesHeader = "lfdem-attributes 1\n";
constexpr const char* kAttributesSuffix = ".attrs";

std::string escaped(const std::string& v) {
  std::string out;
  for (char c : v) {
    if (c == '\\') out += "\\\\";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

std::string unescaped(const std::string& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] == '\\' && i + 1 < v.size()) {
      out += v[i + 1] == 'n' ? '\n' : v[i + 1];
      ++i;
    } else {
      out += v[i];
    }
  }
  return out;
}

}  // namespace

void merge_attributes(FileAttributes& into, const FileAttributes& more) {
  for (const auto& a : more) {
    auto same = std::find_if(into.begin(), into.end(), [&](const auto& b) { return b.first == a.first; });
    if (same == into.end()) into.push_back(a);
    else same->second = a.second;
  }
}

Status save_attributes_beside(Env& env, const std::string& h5_path, const FileAttributes& attributes) {
  std::string text = kAttributesHeader;
  for (const auto& [name, value] : attributes) text += escaped(name) + "=" + escaped(value) + "\n";
  text += format_fnv1a64(fnv1a64(text)) + "\n";
  return env.write_file_atomic(h5_path + kAttributesSuffix, text);
}

FileAttributes load_attributes_beside(Env& env, const std::string& h5_path) {
  const std::string path = h5_path + kAttributesSuffix;
  if (!env.file_exists(path)) return {};
  auto text = env.read_file(path);
  if (!text.ok() || text->empty() || text->back() != '\n') return {};
  const std::size_t last = text->rfind('\n', text->size() - 2);
  if (last == std::string::npos) return {};
  const std::string body = text->substr(0, last + 1);
  if (body.rfind(kAttributesHeader, 0) != 0 ||
      text->substr(last + 1, text->size() - last - 2) != format_fnv1a64(fnv1a64(body)))
    return {};
  FileAttributes out;
  std::size_t pos = std::string(kAttributesHeader).size();
  while (pos < body.size()) {
    const std::size_t end = body.find('\n', pos);
    const std::string line = body.substr(pos, end - pos);
    pos = end + 1;
    // The name never holds '=' unescaped: the first '=' ends it.
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) return {};
    out.emplace_back(unescaped(line.substr(0, eq)), unescaped(line.substr(eq + 1)));
  }
  return out;
}

}  // namespace lfdem::store
