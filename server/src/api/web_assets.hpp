// The dashboard's files (server/web/ and Debian's Chart.js), embedded into lfdemd at build time
// by server/web/embed.cmake, so the daemon serves them with no run-time path. Private to
// server/src. The table is immutable after static initialisation: safe from any thread.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace lfdem::server {

struct WebAsset {
  const char* name;           // URL name under /ui/, e.g. "app.js"
  const unsigned char* data;  // the file's bytes
  std::size_t size;           // in bytes
};

// Every embedded file, in the order server/CMakeLists.txt lists them.
const std::vector<WebAsset>& web_assets();

}  // namespace lfdem::server
