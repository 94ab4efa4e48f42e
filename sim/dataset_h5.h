#pragma once
// A small RAII layer over HDF5's C API, private to sim/dataset_*.cpp (no other file includes
// it, so hdf5.h never leaks into nerp's public headers).
//
// Files are written byte-deterministically: no object timestamps, fixed library-version bounds,
// contiguous datasets allocated at creation, little-endian file types whatever the machine.
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

namespace nerp::sim::h5 {

// Owns one HDF5 identifier and closes it with the matching H5*close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle();
  hid_t get() const { return id_; }
  hid_t release() {  // the caller closes it now
    const hid_t id = id_;
    id_ = -1;
    return id;
  }

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

// Element types stored: float32, float64, int32, int64, uint8 (little-endian in the file).
template <typename T>
struct Type;
template <>
struct Type<float> {
  static hid_t mem() { return H5T_NATIVE_FLOAT; }
  static hid_t file() { return H5T_IEEE_F32LE; }
};
template <>
struct Type<double> {
  static hid_t mem() { return H5T_NATIVE_DOUBLE; }
  static hid_t file() { return H5T_IEEE_F64LE; }
};
template <>
struct Type<std::int32_t> {
  static hid_t mem() { return H5T_NATIVE_INT32; }
  static hid_t file() { return H5T_STD_I32LE; }
};
template <>
struct Type<std::int64_t> {
  static hid_t mem() { return H5T_NATIVE_INT64; }
  static hid_t file() { return H5T_STD_I64LE; }
};
template <>
struct Type<std::uint8_t> {
  static hid_t mem() { return H5T_NATIVE_UINT8; }
  static hid_t file() { return H5T_STD_U8LE; }
};

class File {
 public:
  // Creates (truncates) `path` for writing. throws nerp::Error naming the path.
  static File create(const std::string& path);
  // Closes a created file, flushing its metadata; throws nerp::Error naming the path and the
  // system's reason when that fails (the destructor alone would ignore a failed flush).
  void close();
  // Opens `path` read-only. throws nerp::Error naming the path.
  static File open(const std::string& path);

  // A dataset of shape `dims` (row-major) filled from `data` (product(dims) elements).
  template <typename T>
  void write(const std::string& name, const T* data, const std::vector<hsize_t>& dims);
  template <typename T>
  void write(const std::string& name, const std::vector<T>& v) {
    write(name, v.data(), {static_cast<hsize_t>(v.size())});
  }

  // Shape of a dataset. throws nerp::Error naming the file and dataset when it is missing.
  std::vector<hsize_t> dims(const std::string& name) const;
  // Rows [row, row + rows) of a dataset (all trailing dimensions), row-major.
  template <typename T>
  std::vector<T> read_rows(const std::string& name, hsize_t row, hsize_t rows) const;
  template <typename T>
  std::vector<T> read_all(const std::string& name) const {
    const std::vector<hsize_t> d = dims(name);
    return read_rows<T>(name, 0, d.empty() ? 1 : d[0]);
  }

  // Scalar attributes on the root group.
  void set_attr(const std::string& name, const std::string& value);
  void set_attr(const std::string& name, std::int64_t value);
  std::string attr_string(const std::string& name) const;
  std::int64_t attr_int(const std::string& name) const;

  const std::string& path() const { return path_; }

 private:
  File(Handle file, std::string path) : file_(std::move(file)), path_(std::move(path)) {}
  void write_raw(const std::string& name, hid_t mem, hid_t file_type, const void* data,
                 const std::vector<hsize_t>& dims);
  void read_raw(const std::string& name, hid_t mem, void* out, hsize_t row, hsize_t rows,
                std::size_t elements) const;

  Handle file_;
  std::string path_;
};

template <typename T>
void File::write(const std::string& name, const T* data, const std::vector<hsize_t>& dims) {
  write_raw(name, Type<T>::mem(), Type<T>::file(), data, dims);
}

template <typename T>
std::vector<T> File::read_rows(const std::string& name, hsize_t row, hsize_t rows) const {
  const std::vector<hsize_t> d = dims(name);
  std::size_t per_row = 1;
  for (std::size_t i = 1; i < d.size(); ++i) per_row *= d[i];
  std::vector<T> out(static_cast<std::size_t>(rows) * per_row);
  read_raw(name, Type<T>::mem(), out.data(), row, rows, out.size());
  return out;
}

}  // namespace nerp::sim::h5
