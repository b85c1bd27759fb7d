// store::Status <-> lfdem::Error (store_errors.hpp).
#include "lfdem/driver/store_errors.hpp"

namespace lfdem::driver {

Status from_store(const store::Status& s, const std::string& what) {
  if (s.ok()) return {};
  const std::string reason = what + ": " + s.to_string();
  switch (s.code()) {
    case store::ErrorCode::kInvalidArgument:
      return Error{ErrorCode::kInvalidArgument, {}, reason};
    case store::ErrorCode::kInternal:
      return Error::internal(reason);
    default:  // not found, conflict, corruption, I/O, busy: the files or the database said no
      return Error::io(reason);
  }
}

store::Status to_store(const Status& s) {
  if (s.ok()) return {};
  switch (s.error().code) {
    case ErrorCode::kInvalidArgument:
      return store::Status::invalid(s.message());
    case ErrorCode::kIo:
      return store::Status::io_error(s.message());
    default:
      return store::Status::internal(s.message());
  }
}

}  // namespace lfdem::driver
