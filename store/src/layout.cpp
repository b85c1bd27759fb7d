#include "lfdem/store/layout.hpp"

#include "lfdem/store/env.hpp"
#include "lfdem/store/snapshot_file.hpp"

#include <filesystem>
#include <system_error>

namespace lfdem::store {

std::string database_path(const std::string& data_dir) { return join_path(data_dir, "jobs.db"); }

std::string job_dir(const std::string& data_dir, const std::string& job_id) {
  return join_path(join_path(data_dir, "jobs"), job_id);
}

std::string relative_to_data_dir(std::string text, const std::string& data_dir) {
  if (data_dir.empty()) return text;
  std::error_code ec;
  std::string absolute = std::filesystem::absolute(data_dir, ec).lexically_normal().string();
  if (ec) absolute.clear();
  while (absolute.size() > 1 && absolute.back() == '/') absolute.pop_back();
  std::string given = data_dir;
  while (given.size() > 1 && given.back() == '/') given.pop_back();
  // The longer form first, so the given one cannot cut the absolute one in half.
  for (const std::string& dir : {absolute, given}) {
    if (dir.empty() || dir == "/" || dir == ".") continue;
    const std::string prefix = dir + "/";
    for (std::size_t at = text.find(prefix); at != std::string::npos; at = text.find(prefix, at))
      text.erase(at, prefix.size());
    for (std::size_t at = text.find(dir); at != std::string::npos; at = text.find(dir, at + 1)) {
      const char after = at + dir.size() < text.size() ? text[at + dir.size()] : ' ';
      if (after == ' ' || after == ':' || after == ',' || after == ')' || after == '\'')
        text.replace(at, dir.size(), "the data directory");
    }
  }
  return text;
}

bool is_servable_file_name(const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos || name.find("..") != std::string::npos)
    return false;
  if (name == kResultsFileName || name == kSnapshotsFileName) return true;
  const std::string prefix = "ckpt-", suffix = ".h5";
  return name.size() > prefix.size() + suffix.size() && name.compare(0, prefix.size(), prefix) == 0 &&
         name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string job_id_of_dir(std::string dir) {
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  return dir.substr(dir.rfind('/') + 1);
}

}  // namespace lfdem::store
