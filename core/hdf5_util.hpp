// Thin RAII layer over the HDF5 C API: just what the snapshot, checkpoint and catalogue
// files need. Every failure becomes an InputError naming the file and the object.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

namespace protogal::h5 {

/// Owns one HDF5 identifier and closes it with the right H5*close.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      o.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }
  void reset();
  /// Gives up ownership: the caller closes the identifier.
  hid_t release() {
    const hid_t id = id_;
    id_ = -1;
    return id;
  }

 private:
  hid_t id_ = -1;
};

/// Turns off HDF5's own error printing (we report errors ourselves). Idempotent.
void silence_errors();

Handle create_file(const std::string& path);
/// Writes everything of a file being created to disk and closes it, failing where a full disk
/// or a file-size limit stops the write (the destructor's close cannot report that).
void finish_file(Handle& file);
/// Opens read-only; a missing, truncated or non-HDF5 file gives a clear InputError.
Handle open_file(const std::string& path);
Handle create_group(hid_t loc, const std::string& name);
Handle open_group(hid_t loc, const std::string& name, const std::string& file);
bool exists(hid_t loc, const std::string& name);
bool attr_exists(hid_t loc, const std::string& name);

void write_attr(hid_t loc, const std::string& name, double v);
void write_attr(hid_t loc, const std::string& name, int32_t v);
void write_attr(hid_t loc, const std::string& name, int64_t v);
void write_attr(hid_t loc, const std::string& name, const std::vector<double>& v);
void write_attr(hid_t loc, const std::string& name, const std::vector<uint64_t>& v);
void write_attr(hid_t loc, const std::string& name, const std::vector<uint32_t>& v);
/// Fixed-length string: yt's GADGET frontend crashes on variable-length ones.
void write_attr(hid_t loc, const std::string& name, const std::string& v);

double read_attr_double(hid_t loc, const std::string& name, const std::string& where);
int64_t read_attr_int(hid_t loc, const std::string& name, const std::string& where);
std::vector<double> read_attr_doubles(hid_t loc, const std::string& name, const std::string& where);
std::vector<uint64_t> read_attr_u64s(hid_t loc, const std::string& name, const std::string& where);
std::string read_attr_string(hid_t loc, const std::string& name, const std::string& where);

/// Writes an (n, ncol) dataset of doubles, or a 1-D one when ncol == 1.
Handle write_dataset(hid_t loc, const std::string& name, const double* data, size_t n, size_t ncol);
Handle write_dataset(hid_t loc, const std::string& name, const uint64_t* data, size_t n, size_t ncol = 1);
Handle write_dataset(hid_t loc, const std::string& name, const int32_t* data, size_t n);
/// An (rows, ncol) dataset (1-D when ncol == 1) of double, uint64_t or int32_t, created
/// without data, to be written in pieces by write_rows.
template <class T>
Handle create_dataset(hid_t loc, const std::string& name, size_t rows, size_t ncol = 1);
/// Writes rows [first, first + n) of such a dataset from n * ncol values.
template <class T>
void write_rows(hid_t dataset, const T* data, size_t first, size_t n, size_t ncol);

/// Shape of a dataset: {rows, cols} (cols = 1 for 1-D); checks it is numeric.
struct Shape {
  size_t rows = 0;
  size_t cols = 1;
  bool is_integer = false;
};
Shape dataset_shape(hid_t loc, const std::string& name, const std::string& where);
/// Reads a float or integer dataset converted to double; checks shape (rows, ncol).
std::vector<double> read_doubles(hid_t loc, const std::string& name, size_t rows, size_t ncol,
                                 const std::string& where);
/// ... only rows [first, first + n) (one process's share).
std::vector<double> read_doubles(hid_t loc, const std::string& name, size_t rows, size_t ncol, size_t first,
                                 size_t n, const std::string& where);
/// Reads an integer dataset as uint64; refuses floating-point data.
std::vector<uint64_t> read_u64s(hid_t loc, const std::string& name, size_t rows,
                                const std::string& where);
std::vector<uint64_t> read_u64s(hid_t loc, const std::string& name, size_t rows, size_t first, size_t n,
                                const std::string& where);
std::vector<int32_t> read_i32s(hid_t loc, const std::string& name, size_t rows,
                               const std::string& where);
std::vector<int32_t> read_i32s(hid_t loc, const std::string& name, size_t rows, size_t first, size_t n,
                               const std::string& where);

}  // namespace protogal::h5
