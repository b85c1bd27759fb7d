// The one conversion between the store's error value (lfdem::store::Status, with its own codes)
// and the engine's (lfdem::Error, error.hpp), at the boundary where the run driver calls store/.
#pragma once

#include <string>

#include "lfdem/error.hpp"
#include "lfdem/store/status.hpp"

namespace lfdem::driver {

// `what` says which operation failed: "cannot append to the results". Ok gives an ok Status.
Status from_store(const store::Status& s, const std::string& what);
// The other way, for hosts that answer the store's callers (an Error's message, its code mapped).
store::Status to_store(const Status& s);

}  // namespace lfdem::driver
