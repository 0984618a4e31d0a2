// Finds processes by an environment variable they inherited, for tests that kill the simulator or
// check that nothing a test started is left running. Zombies count as gone: in a container the
// init process may never reap what was reparented to it.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace bamddpg_test {

inline std::string readProcFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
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
    const std::string stat = readProcFile(entry.path() / "stat");
    const size_t paren = stat.rfind(')');
    if (paren == std::string::npos || paren + 2 >= stat.size() || stat[paren + 2] == 'Z') continue;
    const std::string environment = readProcFile(entry.path() / "environ");
    if (environment.rfind(entry_text, 0) == 0 || environment.find('\0' + entry_text) != std::string::npos) {
      found.push_back({static_cast<pid_t>(std::stol(pid)), comm});
    }
  }
  return found;
}

}  // namespace bamddpg_test
