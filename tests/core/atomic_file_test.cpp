// atomic_write / read_file: content replaced, no temp files left, errors name the path.
#include "core/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "support/test_util.h"

namespace nerp {
namespace {

using test::ScratchDir;

std::size_t files_in(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFile, WritesReplacesAndLeavesNoTempFiles) {
  ScratchDir dir;
  const std::string p = dir.file("ckpt.bin");
  atomic_write(p, std::string_view("first version, longer than the second"));
  EXPECT_EQ(read_file(p), "first version, longer than the second");
  atomic_write(p, std::string_view("second"));
  EXPECT_EQ(read_file(p), "second");  // replaced, not overwritten in place (no stale tail)
  EXPECT_EQ(files_in(dir.path()), 1u);
  EXPECT_FALSE(std::filesystem::exists(p + ".tmp." + std::to_string(::getpid())));
}

TEST(AtomicFile, BinaryAndEmptyContent) {
  ScratchDir dir;
  const std::string p = dir.file("b");
  const unsigned char bytes[] = {0, 255, 10, 13, 0, 7};
  atomic_write(p, bytes, sizeof bytes);
  EXPECT_EQ(read_file(p), std::string(reinterpret_cast<const char*>(bytes), sizeof bytes));
  atomic_write(p, nullptr, 0);
  EXPECT_EQ(read_file(p), "");
  // A large write exercises the partial-write loop.
  const std::string big(5 << 20, 'x');
  atomic_write(p, big);
  EXPECT_EQ(read_file(p), big);
}

TEST(AtomicFile, StaleTempFromACrashedRunIsOverwritten) {
  ScratchDir dir;
  const std::string p = dir.file("f");
  atomic_write(p + ".tmp." + std::to_string(::getpid()), std::string_view("garbage garbage"));
  atomic_write(p, std::string_view("ok"));
  EXPECT_EQ(read_file(p), "ok");
  EXPECT_EQ(files_in(dir.path()), 1u);
}

TEST(AtomicFile, FailuresNameThePathAndCleanUp) {
  ScratchDir dir;
  const std::string missing = dir.file("no/such/folder/f");
  EXPECT_ERROR_HAS(atomic_write(missing, std::string_view("x")), missing.c_str(),
                   "No such file or directory");
  // Renaming a file over a non-empty folder fails after the temp file was written.
  std::filesystem::create_directories(dir.file("target/sub"));
  const std::string target = dir.file("target");
  EXPECT_ERROR_HAS(atomic_write(target, std::string_view("x")), target.c_str(), "rename");
  EXPECT_EQ(files_in(dir.path()), 1u);  // only the folder; the temp file was removed
}

TEST(AtomicFile, ReadFileErrorsNameThePath) {
  ScratchDir dir;
  const std::string p = dir.file("absent.yaml");
  EXPECT_ERROR_HAS(read_file(p), (p + ": cannot open: No such file or directory").c_str());
  EXPECT_ERROR_HAS(read_file(dir.path().string()), dir.path().string().c_str(), "cannot read");
}

}  // namespace
}  // namespace nerp
