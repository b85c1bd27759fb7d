#include "lfdem/store/layout.hpp"

#include "lfdem/store/env.hpp"

namespace lfdem::store {

std::string database_path(const std::string& data_dir) { return join_path(data_dir, "jobs.db"); }

std::string job_dir(const std::string& data_dir, const std::string& job_id) {
  return join_path(join_path(data_dir, "jobs"), job_id);
}

bool is_servable_file_name(const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos || name.find("..") != std::string::npos)
    return false;
  if (name == kResultsFileName) return true;
  const std::string prefix = "ckpt-", suffix = ".h5";
  return name.size() > prefix.size() + suffix.size() && name.compare(0, prefix.size(), prefix) == 0 &&
         name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace lfdem::store
