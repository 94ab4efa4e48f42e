#include "core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/error.h"

namespace nerp {
namespace {

std::string errno_text(int err) {
  return std::strerror(err);
}

// Closes a descriptor on every exit path; errors from an explicit close() are checked by hand
// because a failing close can be the only report of a lost write (NFS, quota).
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  int release_and_close() {
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc;
  }

 private:
  int fd_;
};

std::string folder_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// Writes all bytes, riding out partial writes and signals.
bool write_all(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

void write_temp(const std::string& path, const std::string& tmp, const char* data,
                std::size_t size) {
  Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (fd.get() < 0)
    throw Error(path + ": cannot create temp file '" + tmp + "': " + errno_text(errno));
  if (!write_all(fd.get(), data, size)) throw Error(path + ": write failed: " + errno_text(errno));
  if (::fsync(fd.get()) != 0) throw Error(path + ": fsync failed: " + errno_text(errno));
  if (fd.release_and_close() != 0) throw Error(path + ": close failed: " + errno_text(errno));
}

// After rename the new name lives in the folder's entries; without this fsync a power cut can
// bring back the old file even though atomic_write returned.
void fsync_folder(const std::string& path) {
  const std::string folder = folder_of(path);
  Fd fd(::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (fd.get() < 0)
    throw Error(path + ": cannot open folder '" + folder + "' to fsync it: " + errno_text(errno));
  // Some file systems cannot fsync a folder (EINVAL); the rename is as durable as they allow.
  if (::fsync(fd.get()) != 0 && errno != EINVAL && errno != EROFS)
    throw Error(path + ": fsync of folder '" + folder + "' failed: " + errno_text(errno));
}

}  // namespace

void atomic_write(const std::string& path, const void* data, std::size_t size) {
  NERP_CHECK(!path.empty(), "atomic_write: empty path");
  NERP_CHECK(data != nullptr || size == 0, path + ": atomic_write: null data");
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  try {
    write_temp(path, tmp, static_cast<const char*>(data), size);
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
      throw Error(path + ": rename from '" + tmp + "' failed: " + errno_text(errno));
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  fsync_folder(path);
}

void atomic_write(const std::string& path, std::string_view data) {
  atomic_write(path, data.data(), data.size());
}

std::string read_file(const std::string& path) {
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw Error(path + ": cannot open: " + errno_text(errno));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw Error(path + ": cannot read: " + errno_text(errno));
  if (S_ISDIR(st.st_mode)) throw Error(path + ": cannot read: " + errno_text(EISDIR));
  std::string out;
  if (st.st_size > 0) out.reserve(static_cast<std::size_t>(st.st_size));
  // Read until EOF rather than trusting st_size: /proc files and pipes report 0.
  char buf[1 << 16];
  for (;;) {
    const ssize_t r = ::read(fd.get(), buf, sizeof buf);
    if (r < 0) {
      if (errno == EINTR) continue;
      throw Error(path + ": cannot read: " + errno_text(errno));
    }
    if (r == 0) break;
    out.append(buf, static_cast<std::size_t>(r));
  }
  return out;
}

}  // namespace nerp
