#pragma once
// Helpers shared by the tests of every module: scratch folders and error-message checks.
// Included as "support/test_util.h" (tests/CMakeLists.txt puts tests/ on the include path).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <initializer_list>
#include <string>

#include "core/error.h"

namespace nerp::test {

// A fresh folder per test, removed afterwards; named after the test so failures are traceable.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("nerp_test_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The message of the nerp::Error that `f` throws; fails the test if it throws nothing.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a nerp::Error";
  return "";
}

}  // namespace nerp::test

// Expects `stmt` to throw nerp::Error whose message contains every listed substring.
#define EXPECT_ERROR_HAS(stmt, ...)                                                       \
  do {                                                                                    \
    const std::string nerp_msg_ = ::nerp::test::error_of([&] { stmt; });                  \
    for (const std::string& nerp_part_ : std::initializer_list<std::string>{__VA_ARGS__}) \
      EXPECT_NE(nerp_msg_.find(nerp_part_), std::string::npos)                            \
          << "message: " << nerp_msg_ << "\n  missing: " << nerp_part_;                   \
  } while (0)
