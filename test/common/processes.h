// Finds processes by an environment variable they inherited, for tests that kill the simulator or
// check that nothing a test started is left running. Zombies count as gone: in a container the
// init process may never reap what was reparented to it.
#pragma once

#include <fcntl.h>
#include <sys/types.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

namespace bamddpg_test {

// The file's text, or what could be read of it: a process may end while its files are read
// (read(2) then fails with ESRCH, which a std::ifstream turns into an exception).
inline std::string readProcFile(const std::filesystem::path& path) {
  std::string text;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return text;
  char buffer[4096];
  for (ssize_t n; (n = ::read(fd, buffer, sizeof(buffer))) > 0;) text.append(buffer, static_cast<size_t>(n));
  ::close(fd);
  return text;
}

// Whether the process exists and is no zombie (a zombie keeps its command name in /proc).
inline bool isLive(const std::filesystem::path& process_dir) {
  const std::string stat = readProcFile(process_dir / "stat");
  const size_t paren = stat.rfind(')');
  return paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] != 'Z';
}

struct ProcessInfo {
  pid_t pid;
  std::string name;  // /proc/PID/comm without its newline
};

// Live processes whose environment holds `variable` ("NAME=VALUE", whole) and, unless `name` is
// empty, whose command name is `name`.
inline std::vector<ProcessInfo> processesWithVariable(const std::string& variable, const std::string& name = "") {
  std::vector<ProcessInfo> found;
  std::error_code ignored;
  const std::string entry_text = variable + '\0';
  for (const auto& entry : std::filesystem::directory_iterator("/proc", ignored)) {
    const std::string pid = entry.path().filename();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string comm = readProcFile(entry.path() / "comm");
    if (!comm.empty() && comm.back() == '\n') comm.pop_back();
    if (!name.empty() && comm != name) continue;
    if (!isLive(entry.path())) continue;
    const std::string environment = readProcFile(entry.path() / "environ");
    if (environment.rfind(entry_text, 0) == 0 || environment.find('\0' + entry_text) != std::string::npos) {
      found.push_back({static_cast<pid_t>(std::stol(pid)), comm});
    }
  }
  return found;
}

}  // namespace bamddpg_test
