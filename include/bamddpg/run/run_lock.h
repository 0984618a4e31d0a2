// One process per run directory: an exclusive lock on DIR/.lock, held while the object lives.
#pragma once

#include <string>

namespace bamddpg {

class RunDirectoryLock {
 public:
  // Creates `directory` if needed and locks it. Throws std::runtime_error naming the directory
  // and the process that holds it when another one does (two processes writing one run's files
  // would interleave its curve and race its checkpoints).
  explicit RunDirectoryLock(const std::string& directory);
  ~RunDirectoryLock();
  RunDirectoryLock(const RunDirectoryLock&) = delete;
  RunDirectoryLock& operator=(const RunDirectoryLock&) = delete;

  static constexpr const char* kFile = ".lock";

 private:
  int fd_ = -1;
};

}  // namespace bamddpg
