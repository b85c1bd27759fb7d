// Small RAII and typed helpers over the HDF5 C API for the checkpoint and results files.
// Internal to store/. The Debian HDF5 build is thread-safe (H5_HAVE_THREADSAFE: one library
// lock), so these may run on several threads; each handle belongs to one caller.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "lfdem/store/status.hpp"

namespace lfdem::store::h5 {

// An hid_t closed with the right H5*close on destruction.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset();

 private:
  hid_t id_ = H5I_INVALID_HID;
};

// Turns off HDF5's printing of its error stack on this thread for the guard's lifetime
// (failures come back as Status values instead), restoring the previous handler after.
class QuietErrors {
 public:
  QuietErrors();
  ~QuietErrors();
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t old_func_ = nullptr;
  void* old_data_ = nullptr;
};

// "<what>: <innermost HDF5 error description>", as kind `code`.
Status error(const std::string& what, ErrorCode code = ErrorCode::kIoError);

// Attributes on a file, group or dataset. Strings are fixed-length, NUL-terminated.
Status write_attr(hid_t loc, const char* name, const std::string& value);
Status write_attr(hid_t loc, const char* name, double value);
Status write_attr(hid_t loc, const char* name, std::int64_t value);
Status write_attr(hid_t loc, const char* name, std::uint64_t value);
Result<std::string> read_attr_string(hid_t loc, const char* name);
Result<double> read_attr_double(hid_t loc, const char* name);
Result<std::int64_t> read_attr_int64(hid_t loc, const char* name);
Result<std::uint64_t> read_attr_uint64(hid_t loc, const char* name);

// Text that may exceed the 64 KiB attribute limit of the default file format: an attribute
// when short, else a scalar string dataset of the same name. read_text accepts either.
Status write_text(hid_t loc, const char* name, const std::string& value);
Result<std::string> read_text(hid_t loc, const char* name);

// Contiguous datasets of fixed shape (`dims`, product = data.size()).
Status write_dataset(hid_t loc, const char* name, const std::vector<double>& data,
                     const std::vector<hsize_t>& dims);
Status write_dataset(hid_t loc, const char* name, const std::vector<std::int32_t>& data,
                     const std::vector<hsize_t>& dims);

template <typename T>
struct Array {
  std::vector<T> data;
  std::vector<hsize_t> dims;
};
// kCorruption when absent, of another class, or unreadable.
Result<Array<double>> read_dataset_double(hid_t loc, const char* name);
Result<Array<std::int32_t>> read_dataset_int32(hid_t loc, const char* name);

}  // namespace lfdem::store::h5
