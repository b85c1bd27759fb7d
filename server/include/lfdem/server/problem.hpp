// RFC 9457 problem details, the error value that crosses the server's layers: routes turn a
// Problem into an application/problem+json response; the job service returns one instead of
// throwing. Plain data.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

namespace lfdem::server {

struct Problem {
  int status = 500;
  std::string title;   // short, fixed per kind of problem
  std::string detail;  // this occurrence, human-readable
  std::string field;   // offending request field ("model.kn"), empty if none
  std::string type;    // URI reference naming the kind; derived from title when empty

  // detail and field are cut to these many bytes in the document (they may echo request input).
  static constexpr std::size_t kMaxDetailBytes = 1024;
  static constexpr std::size_t kMaxFieldBytes = 256;

  nlohmann::json to_json() const;
  // to_json() as reply text (reply_text).
  std::string body() const;

  static Problem bad_request(std::string detail, std::string field = {});
  static Problem not_found(std::string detail);
  static Problem conflict(std::string detail, std::string field = {});
  static Problem unauthorized(std::string detail);
  static Problem unavailable(std::string detail);
  static Problem too_many(std::string detail);
  static Problem internal(std::string detail);
  // Any other status, with its fixed title (the request guard's 403, 411, 415).
  static Problem of(int status, const char* title, std::string detail, std::string field = {});
};

// A JSON document as the text of a reply: the one serialisation every reply and problem body
// goes through. Strings that are not UTF-8 (a path with %ff, a header's bytes) come out with
// U+FFFD in their place; nlohmann's default would throw from inside an error reply.
std::string reply_text(const nlohmann::json& doc);

// A value or a problem, like std::expected. Copyable when T is.
template <class T>
class Outcome {
 public:
  Outcome(T value) : value_(std::move(value)) {}       // NOLINT: implicit on purpose
  Outcome(Problem p) : problem_(std::move(p)) {}        // NOLINT
  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  T& value() { return *value_; }
  const T& value() const { return *value_; }
  T* operator->() { return &*value_; }
  const Problem& problem() const { return problem_; }

 private:
  std::optional<T> value_;
  Problem problem_;
};

// An Outcome carrying no value.
using Done = Outcome<bool>;
inline Done done() { return Done(true); }

}  // namespace lfdem::server
