// FolderLock: one holder at a time, a clear error naming the holder, released on destruction.
#include "core/folder_lock.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <string>

#include "core/error.h"
#include "support/test_util.h"

namespace nerp {
namespace {

TEST(FolderLock, OneHolderAtATimeAndReleasedOnDestruction) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("nerp-lock-" + std::to_string(::getpid())))
          .string();
  std::filesystem::create_directories(dir);
  {
    const FolderLock first(dir, "nerp eval");
    // flock locks belong to the open file, so a second lock in this process conflicts as
    // another process's would.
    EXPECT_ERROR_HAS(FolderLock(dir, "nerp eval"), dir, "in use by another nerp process",
                     "nerp eval", "pid ");
  }
  std::optional<FolderLock> again;
  EXPECT_NO_THROW(again.emplace(dir, "nerp train"));
  again.reset();
  EXPECT_ERROR_HAS(FolderLock(dir + "/missing", "nerp datagen"), "missing/.nerp.lock",
                   "cannot create");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace nerp
