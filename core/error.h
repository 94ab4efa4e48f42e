#pragma once
// One error type for everything a user can get wrong (a file, a key, a value, a shape).
// Messages name the thing and say what was expected; the CLI prints them and exits non-zero.
#include <stdexcept>
#include <string>

namespace nerp {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// Shape mismatch between tensors; derived so tests can tell it apart.
class ShapeError : public Error {
 public:
  explicit ShapeError(const std::string& what) : Error(what) {}
};

// "file.yaml: train.batch: expected an integer in [1, 4096], got 'abc'"
inline std::string where(const std::string& file, const std::string& key) {
  if (file.empty()) return key;
  if (key.empty()) return file;
  return file + ": " + key;
}

}  // namespace nerp

// Checks that stay on in Release: user input and shapes must never reach undefined behaviour.
#define NERP_CHECK(cond, msg)                           \
  do {                                                  \
    if (!(cond)) throw ::nerp::Error(std::string(msg)); \
  } while (0)
#define NERP_CHECK_SHAPE(cond, msg)                          \
  do {                                                       \
    if (!(cond)) throw ::nerp::ShapeError(std::string(msg)); \
  } while (0)
