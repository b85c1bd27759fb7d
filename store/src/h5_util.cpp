#include "h5_util.hpp"

#include <numeric>

namespace lfdem::store::h5 {

void Handle::reset() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE: H5Fclose(id_); break;
    case H5I_GROUP: H5Gclose(id_); break;
    case H5I_DATASET: H5Dclose(id_); break;
    case H5I_DATASPACE: H5Sclose(id_); break;
    case H5I_DATATYPE: H5Tclose(id_); break;
    case H5I_ATTR: H5Aclose(id_); break;
    case H5I_GENPROP_LST: H5Pclose(id_); break;
    default: H5Idec_ref(id_); break;
  }
  id_ = H5I_INVALID_HID;
}

QuietErrors::QuietErrors() {
  H5Eget_auto2(H5E_DEFAULT, &old_func_, &old_data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}
QuietErrors::~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, old_func_, old_data_); }

namespace {

herr_t innermost(unsigned n, const H5E_error2_t* e, void* out) {
  if (n == 0 && e->desc) *static_cast<std::string*>(out) = e->desc;
  return 0;
}

hid_t string_type(std::size_t len) {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, len + 1);
  H5Tset_strpad(t, H5T_STR_NULLTERM);
  return t;
}

Status write_attr_raw(hid_t loc, const char* name, hid_t file_type, hid_t mem_type,
                      const void* value) {
  if (H5Aexists(loc, name) > 0 && H5Adelete(loc, name) < 0)
    return error(std::string("replace attribute ") + name);
  Handle space(H5Screate(H5S_SCALAR));
  Handle attr(H5Acreate2(loc, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!attr.valid() || H5Awrite(attr.get(), mem_type, value) < 0)
    return error(std::string("write attribute ") + name);
  return {};
}

template <typename T>
Result<T> read_attr_number(hid_t loc, const char* name, hid_t mem_type, H5T_class_t cls) {
  if (H5Aexists(loc, name) <= 0)
    return Status::corruption(std::string("attribute ") + name + " missing");
  Handle attr(H5Aopen(loc, name, H5P_DEFAULT));
  Handle type(H5Aget_type(attr.get()));
  if (!type.valid() || H5Tget_class(type.get()) != cls)
    return Status::corruption(std::string("attribute ") + name + " has the wrong type");
  T v{};
  if (H5Aread(attr.get(), mem_type, &v) < 0)
    return error(std::string("read attribute ") + name, ErrorCode::kCorruption);
  return v;
}

template <typename T>
Status write_dataset_raw(hid_t loc, const char* name, const std::vector<T>& data,
                         const std::vector<hsize_t>& dims, hid_t file_type, hid_t mem_type) {
  const hsize_t n = std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>());
  if (n != data.size()) return Status::invalid(std::string(name) + ": length does not match shape");
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  Handle ds(H5Dcreate2(loc, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!ds.valid()) return error(std::string("create dataset ") + name);
  if (n > 0 && H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    return error(std::string("write dataset ") + name);
  return {};
}

template <typename T>
Result<Array<T>> read_dataset_raw(hid_t loc, const char* name, hid_t mem_type, H5T_class_t cls) {
  if (H5Lexists(loc, name, H5P_DEFAULT) <= 0)
    return Status::corruption(std::string("dataset ") + name + " missing");
  Handle ds(H5Dopen2(loc, name, H5P_DEFAULT));
  if (!ds.valid()) return error(std::string("open dataset ") + name, ErrorCode::kCorruption);
  Handle type(H5Dget_type(ds.get()));
  if (H5Tget_class(type.get()) != cls)
    return Status::corruption(std::string("dataset ") + name + " has the wrong type");
  Handle space(H5Dget_space(ds.get()));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) return error(std::string("shape of ") + name, ErrorCode::kCorruption);
  Array<T> out;
  out.dims.resize(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), out.dims.data(), nullptr);
  const hsize_t n =
      std::accumulate(out.dims.begin(), out.dims.end(), hsize_t{1}, std::multiplies<>());
  out.data.resize(n);
  if (n > 0 && H5Dread(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data.data()) < 0)
    return error(std::string("read dataset ") + name, ErrorCode::kCorruption);
  return out;
}

}  // namespace

Status error(const std::string& what, ErrorCode code) {
  std::string detail;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &detail);
  H5Eclear2(H5E_DEFAULT);
  return Status(code, "HDF5 " + what + (detail.empty() ? "" : ": " + detail));
}

Status write_attr(hid_t loc, const char* name, const std::string& value) {
  Handle type(string_type(value.size()));
  return write_attr_raw(loc, name, type.get(), type.get(), value.c_str());
}
Status write_attr(hid_t loc, const char* name, double value) {
  return write_attr_raw(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}
Status write_attr(hid_t loc, const char* name, std::int64_t value) {
  return write_attr_raw(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
}
Status write_attr(hid_t loc, const char* name, std::uint64_t value) {
  return write_attr_raw(loc, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &value);
}

Result<std::string> read_attr_string(hid_t loc, const char* name) {
  if (H5Aexists(loc, name) <= 0)
    return Status::corruption(std::string("attribute ") + name + " missing");
  Handle attr(H5Aopen(loc, name, H5P_DEFAULT));
  Handle type(H5Aget_type(attr.get()));
  if (!type.valid() || H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
    return Status::corruption(std::string("attribute ") + name + " is not a fixed-length string");
  std::string buf(H5Tget_size(type.get()), '\0');
  if (H5Aread(attr.get(), type.get(), buf.data()) < 0)
    return error(std::string("read attribute ") + name, ErrorCode::kCorruption);
  buf.resize(buf.find('\0') == std::string::npos ? buf.size() : buf.find('\0'));
  return buf;
}
Result<double> read_attr_double(hid_t loc, const char* name) {
  return read_attr_number<double>(loc, name, H5T_NATIVE_DOUBLE, H5T_FLOAT);
}
Result<std::int64_t> read_attr_int64(hid_t loc, const char* name) {
  return read_attr_number<std::int64_t>(loc, name, H5T_NATIVE_INT64, H5T_INTEGER);
}
Result<std::uint64_t> read_attr_uint64(hid_t loc, const char* name) {
  return read_attr_number<std::uint64_t>(loc, name, H5T_NATIVE_UINT64, H5T_INTEGER);
}

Status write_text(hid_t loc, const char* name, const std::string& value) {
  constexpr std::size_t kAttributeLimit = 60000;
  if (value.size() < kAttributeLimit) return write_attr(loc, name, value);
  Handle type(string_type(value.size()));
  Handle space(H5Screate(H5S_SCALAR));
  Handle ds(H5Dcreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!ds.valid() || H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, value.c_str()) < 0)
    return error(std::string("write text dataset ") + name);
  return {};
}

Result<std::string> read_text(hid_t loc, const char* name) {
  if (H5Aexists(loc, name) > 0) return read_attr_string(loc, name);
  if (H5Lexists(loc, name, H5P_DEFAULT) <= 0)
    return Status::corruption(std::string("attribute ") + name + " missing");
  Handle ds(H5Dopen2(loc, name, H5P_DEFAULT));
  Handle type(H5Dget_type(ds.get()));
  if (!type.valid() || H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
    return Status::corruption(std::string("dataset ") + name + " is not a fixed-length string");
  std::string buf(H5Tget_size(type.get()), '\0');
  if (H5Dread(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
    return error(std::string("read text ") + name, ErrorCode::kCorruption);
  buf.resize(buf.find('\0') == std::string::npos ? buf.size() : buf.find('\0'));
  return buf;
}

Status write_dataset(hid_t loc, const char* name, const std::vector<double>& data,
                     const std::vector<hsize_t>& dims) {
  return write_dataset_raw(loc, name, data, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
}
Status write_dataset(hid_t loc, const char* name, const std::vector<std::int32_t>& data,
                     const std::vector<hsize_t>& dims) {
  return write_dataset_raw(loc, name, data, dims, H5T_STD_I32LE, H5T_NATIVE_INT32);
}
Result<Array<double>> read_dataset_double(hid_t loc, const char* name) {
  return read_dataset_raw<double>(loc, name, H5T_NATIVE_DOUBLE, H5T_FLOAT);
}
Result<Array<std::int32_t>> read_dataset_int32(hid_t loc, const char* name) {
  return read_dataset_raw<std::int32_t>(loc, name, H5T_NATIVE_INT32, H5T_INTEGER);
}

}  // namespace lfdem::store::h5
