// RFC 9457 problem documents.
#include "lfdem/server/problem.hpp"

#include <cctype>

namespace lfdem::server {
namespace {

std::string slug(const std::string& title) {
  std::string s;
  for (char c : title) {
    if (std::isalnum(static_cast<unsigned char>(c)))
      s.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    else if (!s.empty() && s.back() != '-')
      s.push_back('-');
  }
  while (!s.empty() && s.back() == '-') s.pop_back();
  return s;
}

Problem make(int status, const char* title, std::string detail, std::string field = {}) {
  Problem p;
  p.status = status;
  p.title = title;
  p.detail = std::move(detail);
  p.field = std::move(field);
  return p;
}

// Request text echoed in a problem (an unknown key, a bad value) is cut to `limit` bytes, on a
// UTF-8 character boundary, so a huge key cannot make a huge reply.
std::string bounded(const std::string& s, std::size_t limit) {
  if (s.size() <= limit) return s;
  std::size_t n = limit;
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  return s.substr(0, n) + "... (" + std::to_string(s.size() - n) + " more bytes)";
}

}  // namespace

nlohmann::json Problem::to_json() const {
  nlohmann::json j;
  j["type"] = type.empty() ? "/problems/" + slug(title) : type;
  j["title"] = title;
  j["status"] = status;
  j["detail"] = bounded(detail, kMaxDetailBytes);
  if (!field.empty()) j["field"] = bounded(field, kMaxFieldBytes);
  return j;
}

std::string Problem::body() const { return reply_text(to_json()); }

std::string reply_text(const nlohmann::json& doc) {
  return doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

Problem Problem::bad_request(std::string detail, std::string field) {
  const char* title = field.empty() ? "Bad request" : "Invalid field";
  return make(400, title, std::move(detail), std::move(field));
}
Problem Problem::not_found(std::string detail) {
  return make(404, "Not found", std::move(detail));
}
Problem Problem::conflict(std::string detail, std::string field) {
  return make(409, "Conflict with the job state", std::move(detail), std::move(field));
}
Problem Problem::unauthorized(std::string detail) {
  return make(401, "Unauthorized", std::move(detail));
}
Problem Problem::unavailable(std::string detail) {
  return make(503, "Service unavailable", std::move(detail));
}
Problem Problem::too_many(std::string detail) {
  return make(429, "Too many requests", std::move(detail));
}
Problem Problem::of(int status, const char* title, std::string detail, std::string field) {
  return make(status, title, std::move(detail), std::move(field));
}
Problem Problem::internal(std::string detail) {
  return make(500, "Internal error", std::move(detail));
}

}  // namespace lfdem::server
