#pragma once
// An exclusive lock on a folder that one long job writes (a dataset, a training run, an
// evaluation): two writers at once would interleave shards, checkpoints or episode lines.
// flock(2) on "<dir>/.nerp.lock", which the kernel releases when the process ends however it
// ends (a kill -9 included), so a stale lock never stands in the way of a resume.
#include <string>

namespace nerp {

class FolderLock {
 public:
  //   requires: dir exists.
  //   ensures:  this process holds the lock until destruction; the lock file names its pid.
  //   throws:   nerp::Error "<dir>: in use by another nerp process (pid N: <what>); wait for it
  //             to finish, or use another folder" when another process holds it, or naming the
  //             lock file and the system's reason when it cannot be made.
  FolderLock(const std::string& dir, const std::string& what);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace nerp
