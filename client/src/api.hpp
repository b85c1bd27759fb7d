// lfdemctl's HTTP layer: one ApiClient per invocation, talking to lfdemd's /v1 API. It knows
// URLs, the bearer token and problem+json errors, and nothing of the engine. Not thread-safe
// (one command uses it from one thread).
#pragma once

#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace httplib {
class Client;
}

namespace lfdemctl {

struct ApiResponse {
  int status = 0;             // HTTP status; 0 when the request never got an answer
  std::string body;
  std::string content_type;
  std::string location;
  // "cannot reach the server at URL: reason. hint" (status is then 0)
  std::string transport_error;
  bool ok() const { return transport_error.empty() && status >= 200 && status < 300; }
};

class ApiClient {
 public:
  // base_url like "http://127.0.0.1:8080"; token may be empty.
  ApiClient(const std::string& base_url, std::string token);
  ~ApiClient();
  ApiClient(const ApiClient&) = delete;
  ApiClient& operator=(const ApiClient&) = delete;

  ApiResponse get(const std::string& path);
  ApiResponse post(const std::string& path, const std::string& json_body,
                   const std::vector<std::pair<std::string, std::string>>& headers = {});
  // Streams the body of a successful GET into out (the body field stays empty then; on an
  // error status the problem document is kept in body).
  ApiResponse download(const std::string& path, std::ostream& out);
  // Reads a text/event-stream; on_event(event, data) returns false to stop.
  ApiResponse events(const std::string& path,
                     const std::function<bool(const std::string&, const std::string&)>& on_event);

  const std::string& base_url() const { return base_url_; }

 private:
  std::string base_url_;
  std::string token_;
  std::unique_ptr<httplib::Client> http_;
};

// "error: Invalid field (400): model.kn must be >= 0 [field model.kn]" from a failed response.
std::string describe_failure(const ApiResponse& r);

// Percent-encodes a query parameter value.
std::string url_encode(const std::string& s);

}  // namespace lfdemctl
