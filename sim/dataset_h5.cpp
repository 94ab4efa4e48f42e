#include "sim/dataset_h5.h"

#include <cerrno>
#include <cstring>
#include <mutex>

#include "core/error.h"

namespace nerp::sim::h5 {
namespace {

// HDF5 prints its own error stack on stderr by default; our errors say what failed instead.
// No atexit clean-up either: after a write that failed (a full disk), H5Fclose fails too and
// leaves the file half-closed, and HDF5 1.10's clean-up at exit then crashed on it. The
// process's exit releases what HDF5 holds; every file nerp opens is closed by its Handle.
void silence_hdf5() {
  static std::once_flag once;
  std::call_once(once, [] {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  });
}

hid_t check(hid_t id, const std::string& path, const std::string& what) {
  if (id < 0) throw Error(path + ": HDF5: " + what + " failed");
  return id;
}

void check(herr_t status, const std::string& path, const std::string& what, int) {
  if (status < 0) throw Error(path + ": HDF5: " + what + " failed");
}

// A call that touches the disk, with the system's reason when it fails: a full disk says "No
// space left on device", not only "writing ... failed". errno is cleared first, so a reason is
// only given when this call set one.
template <typename Call>
auto check_io(const std::string& path, const std::string& what, Call call) {
  errno = 0;
  const auto r = call();
  if (r < 0)
    throw Error(path + ": HDF5: " + what + " failed" +
                (errno != 0 ? std::string(": ") + std::strerror(errno) : std::string()));
  return r;
}

Handle plist(hid_t cls, const std::string& path) {
  return Handle(check(H5Pcreate(cls), path, "H5Pcreate"), &H5Pclose);
}

Handle scalar_string_type(std::size_t size, const std::string& path) {
  Handle t(check(H5Tcopy(H5T_C_S1), path, "H5Tcopy"), &H5Tclose);
  check(H5Tset_size(t.get(), std::max<std::size_t>(size, 1)), path, "H5Tset_size", 0);
  check(H5Tset_strpad(t.get(), H5T_STR_NULLPAD), path, "H5Tset_strpad", 0);
  return t;
}

}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    if (id_ >= 0 && close_) close_(id_);
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
  }
  return *this;
}

Handle::~Handle() {
  if (id_ >= 0 && close_) close_(id_);
}

File File::create(const std::string& path) {
  silence_hdf5();
  // No timestamps on the root group; fixed format versions so the bytes depend only on content.
  Handle fcpl = plist(H5P_FILE_CREATE, path);
  check(H5Pset_obj_track_times(fcpl.get(), false), path, "H5Pset_obj_track_times", 0);
  Handle fapl = plist(H5P_FILE_ACCESS, path);
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18), path,
        "H5Pset_libver_bounds", 0);
  Handle f(check_io(path, "creating the file",
                    [&] { return H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()); }),
           &H5Fclose);
  return File(std::move(f), path);
}

void File::close() {
  check_io(path_, "closing the file (writing its metadata)",
           [&] { return H5Fclose(file_.release()); });
}

File File::open(const std::string& path) {
  silence_hdf5();
  Handle f(check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), path,
                 "opening the file (not an HDF5 file, or damaged)"),
           &H5Fclose);
  return File(std::move(f), path);
}

void File::write_raw(const std::string& name, hid_t mem, hid_t file_type, const void* data,
                     const std::vector<hsize_t>& dims) {
  const std::string what = "writing dataset '" + name + "'";
  Handle space(
      check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), path_, what),
      &H5Sclose);
  Handle dcpl = plist(H5P_DATASET_CREATE, path_);
  check(H5Pset_obj_track_times(dcpl.get(), false), path_, what, 0);
  check(H5Pset_layout(dcpl.get(), H5D_CONTIGUOUS), path_, what, 0);
  check(H5Pset_alloc_time(dcpl.get(), H5D_ALLOC_TIME_EARLY), path_, what, 0);
  check(H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER), path_, what, 0);
  Handle ds(check(H5Dcreate2(file_.get(), name.c_str(), file_type, space.get(), H5P_DEFAULT,
                             dcpl.get(), H5P_DEFAULT),
                  path_, what),
            &H5Dclose);
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  if (n > 0)
    check_io(path_, what,
             [&] { return H5Dwrite(ds.get(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, data); });
}

std::vector<hsize_t> File::dims(const std::string& name) const {
  const std::string what = "dataset '" + name + "' missing or unreadable";
  if (H5Lexists(file_.get(), name.c_str(), H5P_DEFAULT) <= 0)
    throw Error(path_ + ": HDF5: " + what);
  Handle ds(check(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), path_, what), &H5Dclose);
  Handle space(check(H5Dget_space(ds.get()), path_, what), &H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  check(rank, path_, what, 0);
  std::vector<hsize_t> d(static_cast<std::size_t>(rank));
  check(H5Sget_simple_extent_dims(space.get(), d.data(), nullptr), path_, what, 0);
  return d;
}

void File::read_raw(const std::string& name, hid_t mem, void* out, hsize_t row, hsize_t rows,
                    std::size_t elements) const {
  const std::string what = "reading dataset '" + name + "'";
  if (elements == 0) return;
  Handle ds(check(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), path_, what), &H5Dclose);
  Handle space(check(H5Dget_space(ds.get()), path_, what), &H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> d(static_cast<std::size_t>(std::max(rank, 1)), 1);
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), d.data(), nullptr);
  if (rank == 0) {
    check(H5Dread(ds.get(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, out), path_, what, 0);
    return;
  }
  if (row + rows > d[0])
    throw Error(path_ + ": HDF5: " + what + ": rows [" + std::to_string(row) + ", " +
                std::to_string(row + rows) + ") beyond its " + std::to_string(d[0]) + " rows");
  std::vector<hsize_t> start(d.size(), 0), count = d;
  start[0] = row;
  count[0] = rows;
  check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                            nullptr),
        path_, what, 0);
  Handle mspace(
      check(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), path_, what),
      &H5Sclose);
  check(H5Dread(ds.get(), mem, mspace.get(), space.get(), H5P_DEFAULT, out), path_, what, 0);
}

void File::set_attr(const std::string& name, const std::string& value) {
  const std::string what = "writing attribute '" + name + "'";
  Handle type = scalar_string_type(value.size(), path_);
  Handle space(check(H5Screate(H5S_SCALAR), path_, what), &H5Sclose);
  Handle a(check(H5Acreate2(file_.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                            H5P_DEFAULT),
                 path_, what),
           &H5Aclose);
  // Null-padded to the type's size; a zero-length string is stored as one NUL.
  std::string padded = value;
  padded.resize(std::max<std::size_t>(value.size(), 1), '\0');
  check(H5Awrite(a.get(), type.get(), padded.data()), path_, what, 0);
}

void File::set_attr(const std::string& name, std::int64_t value) {
  const std::string what = "writing attribute '" + name + "'";
  Handle space(check(H5Screate(H5S_SCALAR), path_, what), &H5Sclose);
  Handle a(check(H5Acreate2(file_.get(), name.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT,
                            H5P_DEFAULT),
                 path_, what),
           &H5Aclose);
  check(H5Awrite(a.get(), H5T_NATIVE_INT64, &value), path_, what, 0);
}

std::string File::attr_string(const std::string& name) const {
  const std::string what = "attribute '" + name + "' missing or unreadable";
  Handle a(check(H5Aopen(file_.get(), name.c_str(), H5P_DEFAULT), path_, what), &H5Aclose);
  Handle type(check(H5Aget_type(a.get()), path_, what), &H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
    throw Error(path_ + ": HDF5: attribute '" + name + "' is not a fixed-length string");
  const std::size_t size = H5Tget_size(type.get());
  std::string s(size, '\0');
  Handle mem = scalar_string_type(size, path_);
  check(H5Aread(a.get(), mem.get(), s.data()), path_, what, 0);
  s.resize(s.find('\0') == std::string::npos ? s.size() : s.find('\0'));
  return s;
}

std::int64_t File::attr_int(const std::string& name) const {
  const std::string what = "attribute '" + name + "' missing or unreadable";
  Handle a(check(H5Aopen(file_.get(), name.c_str(), H5P_DEFAULT), path_, what), &H5Aclose);
  std::int64_t v = 0;
  check(H5Aread(a.get(), H5T_NATIVE_INT64, &v), path_, what, 0);
  return v;
}

}  // namespace nerp::sim::h5
