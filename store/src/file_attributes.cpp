// Reading a file's provenance (lfdem/store/file_attributes.hpp).
#include "lfdem/store/file_attributes.hpp"

#include <unistd.h>

#include "h5_util.hpp"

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

}  // namespace lfdem::store
