#include "lfdem/error.hpp"

namespace lfdem {

const char* error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument: return "invalid_argument";
    case ErrorCode::kNumerical: return "numerical";
    case ErrorCode::kInterrupted: return "interrupted";
    case ErrorCode::kIo: return "io";
    case ErrorCode::kInternal: return "internal";
  }
  return "internal";
}

}  // namespace lfdem
