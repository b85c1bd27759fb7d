// Errors as values across the store/ boundary: Status for operations without a payload and
// Result<T> for those with one. Nothing in store/ throws past its public functions.
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace lfdem::store {

enum class ErrorCode {
  kOk = 0,
  kNotFound,         // no such job / file / checkpoint
  kInvalidArgument,  // the caller's input is malformed (bad JSON, non-increasing strain, ...)
  kConflict,         // the job's state forbids the operation (transition not allowed, not owner,
                     // idempotency key reused with another spec)
  kCorruption,       // a file failed validation (truncated, bad checksum, wrong format version)
  kIoError,          // the operating system refused a file operation
  kBusy,             // SQLite stayed locked past the busy timeout
  kNoSpace,          // the disk (or the quota) is full: ENOSPC, EDQUOT, SQLITE_FULL
  kInternal,         // a library call failed in a way that points to a bug
};

const char* error_code_name(ErrorCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  Status(ErrorCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status ok_status() { return Status(); }
  static Status not_found(std::string m) { return {ErrorCode::kNotFound, std::move(m)}; }
  static Status invalid(std::string m) { return {ErrorCode::kInvalidArgument, std::move(m)}; }
  static Status conflict(std::string m) { return {ErrorCode::kConflict, std::move(m)}; }
  static Status corruption(std::string m) { return {ErrorCode::kCorruption, std::move(m)}; }
  static Status io_error(std::string m) { return {ErrorCode::kIoError, std::move(m)}; }
  static Status busy(std::string m) { return {ErrorCode::kBusy, std::move(m)}; }
  static Status no_space(std::string m) { return {ErrorCode::kNoSpace, std::move(m)}; }
  static Status internal(std::string m) { return {ErrorCode::kInternal, std::move(m)}; }

  bool ok() const { return code_ == ErrorCode::kOk; }
  ErrorCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "not_found: job j-000007 does not exist"; "ok" when ok.
  std::string to_string() const;

 private:
  ErrorCode code_ = ErrorCode::kOk;
  std::string message_;
};

// A value or the Status that explains why there is none. Never holds both.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}                 // NOLINT: implicit on purpose
  Result(Status status) : status_(std::move(status)) {          // NOLINT
    if (status_.ok()) status_ = Status::internal("Result built from an ok Status without value");
  }

  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Status& status() const { return status_; }

  // Precondition: ok().
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() & { return *value_; }
  const T& operator*() const& { return *value_; }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace lfdem::store
