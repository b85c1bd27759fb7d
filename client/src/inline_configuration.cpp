// read_local_file and inline_configuration_file (inline_configuration.hpp).
#include "inline_configuration.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace lfdemctl {

namespace fs = std::filesystem;

bool read_local_file(const std::string& path, std::size_t max_bytes, std::string& content,
                     std::string& error) {
  // O_NONBLOCK: opening a FIFO by mistake returns at once and is then refused.
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error = "cannot open " + path + ": " + std::strerror(errno);
    return false;
  }
  struct stat st {};
  bool ok = false;
  if (fstat(fd, &st) != 0) {
    error = "cannot read " + path + ": " + std::strerror(errno);
  } else if (!S_ISREG(st.st_mode)) {
    error = path + " is not a regular file";
  } else if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    error = path + " is larger than " + std::to_string(max_bytes) + " bytes";
  } else {
    content.assign(static_cast<std::size_t>(st.st_size), '\0');
    std::size_t used = 0;
    ok = true;
    while (used < content.size()) {
      const ssize_t n = read(fd, &content[used], content.size() - used);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        error = "cannot read " + path + (n < 0 ? std::string(": ") + std::strerror(errno)
                                               : std::string(": it shrank while read"));
        ok = false;
        break;
      }
      used += static_cast<std::size_t>(n);
    }
  }
  close(fd);
  return ok;
}

template <class Json>
bool inline_configuration_file(Json& conf, const std::string& spec_path, std::string& error) {
  if (!conf.is_object() || !conf.contains("file") || !conf["file"].is_string()) return true;
  fs::path p(conf["file"].template get<std::string>());
  if (p.is_relative()) p = fs::absolute(fs::path(spec_path)).parent_path() / p;
  const std::string path = p.lexically_normal().string();
  std::string text;
  if (!read_local_file(path, kMaxInlineConfigurationBytes, text, error)) {
    error = "configuration.file: " + error;
    return false;
  }
  conf.erase("file");
  conf["inline"] = std::move(text);
  return true;
}

template <class Json>
bool read_json_object_file(const std::string& path, const char* what, Json& out,
                           std::string& error) {
  std::string text;
  if (!read_local_file(path, kMaxInlineConfigurationBytes + (1u << 20), text, error)) {
    error = std::string("cannot read ") + what + " file: " + error;
    return false;
  }
  try {
    out = Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line L, column C: ...".
    std::string what = e.what();
    if (auto at = what.find("] "); what.rfind("[json.exception", 0) == 0 && at != std::string::npos)
      what = what.substr(at + 2);
    error = path + " is not valid JSON: " + what;
    return false;
  }
  if (!out.is_object()) {
    error = path + " is not a JSON object (it holds " + std::string(out.type_name()) + ")";
    return false;
  }
  return true;
}

template bool read_json_object_file<nlohmann::json>(const std::string&, const char*,
                                                    nlohmann::json&, std::string&);
template bool read_json_object_file<nlohmann::ordered_json>(const std::string&, const char*,
                                                            nlohmann::ordered_json&,
                                                            std::string&);
template bool inline_configuration_file<nlohmann::json>(nlohmann::json&, const std::string&,
                                                        std::string&);
template bool inline_configuration_file<nlohmann::ordered_json>(nlohmann::ordered_json&,
                                                                const std::string&, std::string&);

}  // namespace lfdemctl
