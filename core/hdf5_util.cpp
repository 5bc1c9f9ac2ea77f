#include "hdf5_util.hpp"

#include <filesystem>

#include "error.hpp"

namespace protogal::h5 {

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
    default: break;
  }
  id_ = -1;
}

void silence_errors() {
  // At exit HDF5 closes whatever is still open, and a file whose write failed (a full disk)
  // is left half-closed: that clean-up crashed the process after its error message. Every
  // file is closed by its Handle, so the library's exit handler is not needed. (It must be
  // declined before the library's first use: the first thing create_file and open_file do.)
  static const bool no_exit_handler = H5dont_atexit() >= 0;
  (void)no_exit_handler;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

namespace {

[[noreturn]] void fail(const std::string& what) { throw InputError(what); }

Handle checked(hid_t id, const std::string& what) {
  if (id < 0) fail(what);
  return Handle(id);
}

template <class T>
void write_attr_array(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                      const T* data, hsize_t n) {
  Handle space = checked(H5Screate_simple(1, &n, nullptr), "cannot create dataspace for " + name);
  if (H5Aexists(loc, name.c_str()) > 0) H5Adelete(loc, name.c_str());
  Handle attr = checked(H5Acreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                        "cannot create attribute " + name);
  if (H5Awrite(attr.get(), mem_type, data) < 0) fail("cannot write attribute " + name);
}

template <class T>
void write_attr_scalar(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, T v) {
  Handle space = checked(H5Screate(H5S_SCALAR), "cannot create dataspace for " + name);
  if (H5Aexists(loc, name.c_str()) > 0) H5Adelete(loc, name.c_str());
  Handle attr = checked(H5Acreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                        "cannot create attribute " + name);
  if (H5Awrite(attr.get(), mem_type, &v) < 0) fail("cannot write attribute " + name);
}

Handle open_attr(hid_t loc, const std::string& name, const std::string& where) {
  if (H5Aexists(loc, name.c_str()) <= 0) fail(where + ": missing attribute " + name);
  return checked(H5Aopen(loc, name.c_str(), H5P_DEFAULT), where + ": cannot open attribute " + name);
}

size_t attr_size(hid_t attr) {
  Handle space(H5Aget_space(attr));
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  return n < 0 ? 0 : static_cast<size_t>(n);
}

H5T_class_t attr_class(hid_t attr) {
  Handle t(H5Aget_type(attr));
  return H5Tget_class(t.get());
}

template <class T>
std::vector<T> read_attr_numbers(hid_t loc, const std::string& name, const std::string& where,
                                 hid_t mem_type, bool integer_only) {
  Handle attr = open_attr(loc, name, where);
  const auto cls = attr_class(attr.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT)
    fail(where + ": attribute " + name + " is not numeric");
  if (integer_only && cls != H5T_INTEGER)
    fail(where + ": attribute " + name + " should be an integer, found floating point");
  std::vector<T> v(attr_size(attr.get()));
  if (v.empty()) fail(where + ": attribute " + name + " is empty");
  if (H5Aread(attr.get(), mem_type, v.data()) < 0) fail(where + ": cannot read attribute " + name);
  return v;
}

Handle dataspace_2d(size_t n, size_t ncol) {
  hsize_t dims[2] = {n, ncol};
  return checked(H5Screate_simple(ncol == 1 ? 1 : 2, dims, nullptr), "cannot create dataspace");
}

}  // namespace

Handle create_file(const std::string& path) {
  silence_errors();
  return checked(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                 "cannot create HDF5 file '" + path + "'");
}

void finish_file(Handle& file) {
  if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) fail("cannot flush it (is the disk full?)");
  // Objects still open keep the file open past H5Fclose; the flush above has written them.
  if (H5Fclose(file.release()) < 0) fail("cannot close it (is the disk full?)");
}

Handle open_file(const std::string& path) {
  silence_errors();
  if (!std::filesystem::exists(path)) fail("'" + path + "': no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0)
    fail("'" + path + "': not an HDF5 file (or truncated: no valid superblock)");
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) fail("'" + path + "': cannot open as HDF5 (truncated or damaged)");
  return Handle(f);
}

Handle create_group(hid_t loc, const std::string& name) {
  return checked(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                 "cannot create group " + name);
}

Handle open_group(hid_t loc, const std::string& name, const std::string& file) {
  if (!exists(loc, name)) fail("'" + file + "': missing group /" + name);
  return checked(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), "'" + file + "': cannot open group /" + name);
}

bool exists(hid_t loc, const std::string& name) { return H5Lexists(loc, name.c_str(), H5P_DEFAULT) > 0; }
bool attr_exists(hid_t loc, const std::string& name) { return H5Aexists(loc, name.c_str()) > 0; }

void write_attr(hid_t loc, const std::string& n, double v) {
  write_attr_scalar(loc, n, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v);
}
void write_attr(hid_t loc, const std::string& n, int32_t v) {
  write_attr_scalar(loc, n, H5T_STD_I32LE, H5T_NATIVE_INT32, v);
}
void write_attr(hid_t loc, const std::string& n, int64_t v) {
  write_attr_scalar(loc, n, H5T_STD_I64LE, H5T_NATIVE_INT64, v);
}
void write_attr(hid_t loc, const std::string& n, const std::vector<double>& v) {
  write_attr_array(loc, n, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), v.size());
}
void write_attr(hid_t loc, const std::string& n, const std::vector<uint64_t>& v) {
  write_attr_array(loc, n, H5T_STD_U64LE, H5T_NATIVE_UINT64, v.data(), v.size());
}
void write_attr(hid_t loc, const std::string& n, const std::vector<uint32_t>& v) {
  write_attr_array(loc, n, H5T_STD_U32LE, H5T_NATIVE_UINT32, v.data(), v.size());
}
void write_attr(hid_t loc, const std::string& n, const std::string& v) {
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), v.empty() ? 1 : v.size());
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  Handle space = checked(H5Screate(H5S_SCALAR), "cannot create dataspace for " + n);
  if (H5Aexists(loc, n.c_str()) > 0) H5Adelete(loc, n.c_str());
  Handle attr = checked(H5Acreate2(loc, n.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                        "cannot create attribute " + n);
  const std::string s = v.empty() ? std::string(1, '\0') : v;
  if (H5Awrite(attr.get(), type.get(), s.data()) < 0) fail("cannot write attribute " + n);
}

double read_attr_double(hid_t loc, const std::string& name, const std::string& where) {
  auto v = read_attr_numbers<double>(loc, name, where, H5T_NATIVE_DOUBLE, false);
  if (v.size() != 1) fail(where + ": attribute " + name + " should be a scalar");
  return v[0];
}

int64_t read_attr_int(hid_t loc, const std::string& name, const std::string& where) {
  auto v = read_attr_numbers<int64_t>(loc, name, where, H5T_NATIVE_INT64, true);
  if (v.size() != 1) fail(where + ": attribute " + name + " should be a scalar");
  return v[0];
}

std::vector<double> read_attr_doubles(hid_t loc, const std::string& name, const std::string& where) {
  return read_attr_numbers<double>(loc, name, where, H5T_NATIVE_DOUBLE, false);
}

std::vector<uint64_t> read_attr_u64s(hid_t loc, const std::string& name, const std::string& where) {
  return read_attr_numbers<uint64_t>(loc, name, where, H5T_NATIVE_UINT64, true);
}

std::string read_attr_string(hid_t loc, const std::string& name, const std::string& where) {
  Handle attr = open_attr(loc, name, where);
  Handle type(H5Aget_type(attr.get()));
  if (H5Tget_class(type.get()) != H5T_STRING) fail(where + ": attribute " + name + " is not a string");
  if (H5Tis_variable_str(type.get()) > 0) {
    char* s = nullptr;
    Handle mem(H5Tcopy(H5T_C_S1));
    H5Tset_size(mem.get(), H5T_VARIABLE);
    if (H5Aread(attr.get(), mem.get(), &s) < 0) fail(where + ": cannot read attribute " + name);
    std::string out = s ? s : "";
    H5free_memory(s);
    return out;
  }
  const size_t n = H5Tget_size(type.get());
  std::string s(n, '\0');
  if (H5Aread(attr.get(), type.get(), s.data()) < 0) fail(where + ": cannot read attribute " + name);
  s.resize(s.find('\0') == std::string::npos ? n : s.find('\0'));
  return s;
}

namespace {
template <class T>
struct Element;
template <>
struct Element<double> {
  static hid_t file() { return H5T_IEEE_F64LE; }
  static hid_t memory() { return H5T_NATIVE_DOUBLE; }
};
template <>
struct Element<uint64_t> {
  static hid_t file() { return H5T_STD_U64LE; }
  static hid_t memory() { return H5T_NATIVE_UINT64; }
};
template <>
struct Element<int32_t> {
  static hid_t file() { return H5T_STD_I32LE; }
  static hid_t memory() { return H5T_NATIVE_INT32; }
};
}  // namespace

template <class T>
Handle create_dataset(hid_t loc, const std::string& name, size_t rows, size_t ncol) {
  Handle space = dataspace_2d(rows, ncol);
  return checked(H5Dcreate2(loc, name.c_str(), Element<T>::file(), space.get(), H5P_DEFAULT, H5P_DEFAULT,
                            H5P_DEFAULT),
                 "cannot create dataset " + name);
}
template Handle create_dataset<double>(hid_t, const std::string&, size_t, size_t);
template Handle create_dataset<uint64_t>(hid_t, const std::string&, size_t, size_t);
template Handle create_dataset<int32_t>(hid_t, const std::string&, size_t, size_t);

template <class T>
void write_rows(hid_t dataset, const T* data, size_t first, size_t n, size_t ncol) {
  if (n == 0) return;
  Handle file_space(H5Dget_space(dataset));
  const hsize_t start[2] = {hsize_t(first), 0}, count[2] = {hsize_t(n), hsize_t(ncol)};
  const hsize_t mem_dims[1] = {hsize_t(n * ncol)};
  Handle mem_space(H5Screate_simple(1, mem_dims, nullptr));
  if (H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0 ||
      H5Dwrite(dataset, Element<T>::memory(), mem_space.get(), file_space.get(), H5P_DEFAULT, data) < 0) {
    char name[256] = "";
    H5Iget_name(dataset, name, sizeof name);
    fail("cannot write rows " + std::to_string(first) + "-" + std::to_string(first + n) + " of dataset " + name);
  }
}
template void write_rows<double>(hid_t, const double*, size_t, size_t, size_t);
template void write_rows<uint64_t>(hid_t, const uint64_t*, size_t, size_t, size_t);
template void write_rows<int32_t>(hid_t, const int32_t*, size_t, size_t, size_t);

Handle write_dataset(hid_t loc, const std::string& name, const double* data, size_t n, size_t ncol) {
  Handle ds = create_dataset<double>(loc, name, n, ncol);
  write_rows(ds.get(), data, 0, n, ncol);
  return ds;
}

Handle write_dataset(hid_t loc, const std::string& name, const uint64_t* data, size_t n, size_t ncol) {
  Handle ds = create_dataset<uint64_t>(loc, name, n, ncol);
  write_rows(ds.get(), data, 0, n, ncol);
  return ds;
}

Handle write_dataset(hid_t loc, const std::string& name, const int32_t* data, size_t n) {
  Handle ds = create_dataset<int32_t>(loc, name, n, 1);
  write_rows(ds.get(), data, 0, n, 1);
  return ds;
}

Shape dataset_shape(hid_t loc, const std::string& name, const std::string& where) {
  if (!exists(loc, name)) fail(where + ": missing dataset " + name);
  Handle ds = checked(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), where + ": cannot open dataset " + name);
  Handle type(H5Dget_type(ds.get()));
  const auto cls = H5Tget_class(type.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT)
    fail(where + ": dataset " + name + " is not numeric");
  Handle space(H5Dget_space(ds.get()));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 1 || rank > 2) fail(where + ": dataset " + name + " should be 1-D or 2-D");
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  return Shape{static_cast<size_t>(dims[0]), rank == 2 ? static_cast<size_t>(dims[1]) : 1,
               cls == H5T_INTEGER};
}

namespace {
void check_shape(const Shape& s, size_t rows, size_t ncol, const std::string& name,
                 const std::string& where) {
  if (s.rows != rows || s.cols != ncol)
    fail(where + ": dataset " + name + " has shape (" + std::to_string(s.rows) + ", " +
         std::to_string(s.cols) + "), expected (" + std::to_string(rows) + ", " +
         std::to_string(ncol) + ") from the header particle counts");
}

/// Rows [first, first + n) of a (rows, ncol) dataset; the whole of it when that is all.
template <class T>
std::vector<T> read_rows(hid_t loc, const std::string& name, size_t rows, size_t ncol, size_t first, size_t n,
                         hid_t mem_type, const std::string& where) {
  if (first + n > rows)
    fail(where + ": rows " + std::to_string(first) + "-" + std::to_string(first + n) + " of dataset " + name +
         " asked for, but it has " + std::to_string(rows));
  Handle ds = checked(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), where + ": cannot open dataset " + name);
  std::vector<T> v(n * ncol);
  if (v.empty()) return v;
  herr_t status;
  if (first == 0 && n == rows) {
    status = H5Dread(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  } else {
    Handle file_space(H5Dget_space(ds.get()));
    const hsize_t start[2] = {hsize_t(first), 0}, count[2] = {hsize_t(n), hsize_t(ncol)};
    H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
    const hsize_t mem_dims[1] = {hsize_t(n * ncol)};
    Handle mem_space(H5Screate_simple(1, mem_dims, nullptr));
    status = H5Dread(ds.get(), mem_type, mem_space.get(), file_space.get(), H5P_DEFAULT, v.data());
  }
  if (status < 0) fail(where + ": cannot read dataset " + name + " (truncated file?)");
  return v;
}
}  // namespace

std::vector<double> read_doubles(hid_t loc, const std::string& name, size_t rows, size_t ncol,
                                 const std::string& where) {
  return read_doubles(loc, name, rows, ncol, 0, rows, where);
}

std::vector<double> read_doubles(hid_t loc, const std::string& name, size_t rows, size_t ncol, size_t first,
                                 size_t n, const std::string& where) {
  check_shape(dataset_shape(loc, name, where), rows, ncol, name, where);
  return read_rows<double>(loc, name, rows, ncol, first, n, H5T_NATIVE_DOUBLE, where);
}

std::vector<uint64_t> read_u64s(hid_t loc, const std::string& name, size_t rows,
                                const std::string& where) {
  return read_u64s(loc, name, rows, 0, rows, where);
}

std::vector<uint64_t> read_u64s(hid_t loc, const std::string& name, size_t rows, size_t first, size_t n,
                                const std::string& where) {
  const Shape s = dataset_shape(loc, name, where);
  check_shape(s, rows, 1, name, where);
  if (!s.is_integer) fail(where + ": dataset " + name + " should hold integers, found floating point");
  return read_rows<uint64_t>(loc, name, rows, 1, first, n, H5T_NATIVE_UINT64, where);
}

std::vector<int32_t> read_i32s(hid_t loc, const std::string& name, size_t rows,
                               const std::string& where) {
  return read_i32s(loc, name, rows, 0, rows, where);
}

std::vector<int32_t> read_i32s(hid_t loc, const std::string& name, size_t rows, size_t first, size_t n,
                               const std::string& where) {
  const Shape s = dataset_shape(loc, name, where);
  check_shape(s, rows, 1, name, where);
  if (!s.is_integer) fail(where + ": dataset " + name + " should hold integers, found floating point");
  return read_rows<int32_t>(loc, name, rows, 1, first, n, H5T_NATIVE_INT32, where);
}

}  // namespace protogal::h5
