#include "bamddpg/run/run_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace bamddpg {

namespace {

std::string holderOf(int fd) {
  char text[32] = {};
  const ssize_t got = ::pread(fd, text, sizeof(text) - 1, 0);
  const std::string pid = got > 0 ? std::string(text, static_cast<size_t>(got)) : "";
  return pid.empty() ? "another process" : "process " + pid.substr(0, pid.find('\n'));
}

}  // namespace

RunDirectoryLock::RunDirectoryLock(const std::string& directory) {
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) throw std::runtime_error("run directory " + directory + ": cannot create it: " + error.message());
  const std::string path = directory + "/" + kFile;
  // O_CLOEXEC: a race or a zygote started by this process must not hold the lock after it.
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0)
    throw std::runtime_error("run directory " + directory + ": cannot open " + path + ": " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int why = errno;
    const std::string holder = holderOf(fd_);
    ::close(fd_);
    fd_ = -1;
    if (why == EWOULDBLOCK) {
      throw std::runtime_error("run directory " + directory + " is in use by " + holder +
                               ": one process per run directory (wait for it, or stop it first)");
    }
    throw std::runtime_error("run directory " + directory + ": cannot lock " + path + ": " + std::strerror(why));
  }
  // The holder's pid, for the message a second process prints. The lock is the flock: without
  // the note, that message names "another process".
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) (void)!::pwrite(fd_, pid.data(), pid.size(), 0);
}

RunDirectoryLock::~RunDirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

}  // namespace bamddpg
