#include "bamddpg/envs/torcs/torcs_launch_spec.h"

#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace bamddpg {

TorcsLaunchSpec parseTorcsLaunchSpec(const std::string& text) {
  TorcsLaunchSpec spec;
  size_t begin = 0;
  while (begin < text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(begin, end - begin);
    begin = end + 1;
    const size_t space = line.find(' ');
    const std::string key = line.substr(0, space);
    const std::string value = space == std::string::npos ? "" : line.substr(space + 1);
    if (space == std::string::npos || (value.empty() && key != "arg")) {
      throw std::runtime_error("torcs race: the launcher's line '" + line + "' is not 'key value'");
    }
    if (key == "dir") {
      spec.dir = value;
    } else if (key == "log") {
      spec.log = value;
    } else if (key == "results") {
      spec.results = value;
    } else if (key == "group") {
      char* end = nullptr;
      const long group = std::strtol(value.c_str(), &end, 10);
      if (*end != '\0' || group <= 1 || group > std::numeric_limits<pid_t>::max()) {
        throw std::runtime_error("torcs race: the launcher's process group '" + value + "' is not a process number");
      }
      spec.group = static_cast<pid_t>(group);
    } else if (key == "env") {
      if (value.find('=') == std::string::npos || value.front() == '=') {
        throw std::runtime_error("torcs race: the launcher's variable '" + value + "' is not NAME=VALUE");
      }
      spec.env.push_back(value);
    } else if (key == "arg") {
      spec.args.push_back(value);
    } else {
      throw std::runtime_error("torcs race: the launcher said '" + line + "', which is not part of a race's start");
    }
  }
  if (spec.dir.empty() || spec.log.empty() || spec.group <= 0 || spec.args.empty() || spec.args.front().empty()) {
    throw std::runtime_error("torcs race: the launcher's specification lacks a directory, a log, a group or a program");
  }
  return spec;
}

}  // namespace bamddpg
