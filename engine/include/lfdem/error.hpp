// The engine's one error value and its expected-like result. Every engine function that can
// fail returns Status (no payload) or Result<T>; nothing in the engine's face throws. The
// layers above convert an Error once, at their own boundary (store/: store::Status; the
// daemon's HTTP edge: a Problem with "field" and "detail").
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace lfdem {

enum class ErrorCode {
  kInvalidArgument,  // a config, spec field, configuration or state breaks a rule
  kNumerical,        // factorisation failure, time-step collapse, non-finite values
  kInterrupted,      // a stop request (cancel, pause, shutdown) was seen before the target
  kIo,               // a file could not be read or written
  kInternal,         // a broken invariant: a bug
};

const char* error_code_name(ErrorCode code);

// What went wrong, where: `field` is the dotted spec path when one is to blame
// ("model.kn"), empty otherwise; `reason` reads after it ("must be >= 0 (got -1)").
struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string field;
  std::string reason;

  static Error invalid(std::string field, std::string reason) {
    return {ErrorCode::kInvalidArgument, std::move(field), std::move(reason)};
  }
  static Error numerical(std::string reason) { return {ErrorCode::kNumerical, {}, std::move(reason)}; }
  static Error interrupted(std::string reason) {
    return {ErrorCode::kInterrupted, {}, std::move(reason)};
  }
  static Error io(std::string reason) { return {ErrorCode::kIo, {}, std::move(reason)}; }
  static Error internal(std::string reason) { return {ErrorCode::kInternal, {}, std::move(reason)}; }

  // "model.kn must be >= 0 (got -1)", or the reason alone when no field is named.
  std::string message() const { return field.empty() ? reason : field + " " + reason; }
};

// A value or the Error that explains why there is none; never both.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & {
    assert(ok());
    return std::get<0>(v_);
  }
  const T& value() const& {
    assert(ok());
    return std::get<0>(v_);
  }
  T&& value() && {
    assert(ok());
    return std::get<0>(std::move(v_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  const Error& error() const {
    assert(!ok());
    return std::get<1>(v_);
  }

 private:
  std::variant<T, Error> v_;
};

// Success or an Error, for operations without a payload.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT(google-explicit-constructor)
  static Status ok_status() { return {}; }

  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const {
    assert(!ok());
    return *error_;
  }
  // The error's message, empty when ok.
  std::string message() const { return ok() ? std::string() : error_->message(); }

 private:
  std::optional<Error> error_;
};

}  // namespace lfdem
