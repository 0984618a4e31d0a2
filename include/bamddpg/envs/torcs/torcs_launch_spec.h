// What scripts/torcs_race.sh --serve prints before its "ready": how TorcsRace starts torcs-bin.
// A line protocol between the script and the core, so that the script stays the one place that
// knows the race files and torcs-bin's arguments and environment.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace bamddpg {

struct TorcsLaunchSpec {
  std::string dir;                // the working directory
  std::string log;                // standard output and error go here
  std::string results;            // where TORCS writes a finished race's results
  pid_t group = -1;               // the process group every race runs in (the guard's)
  std::vector<std::string> env;   // NAME=VALUE, over this process's own environment
  std::vector<std::string> args;  // the program and its arguments
};
// Throws std::runtime_error for text that is not a whole specification.
TorcsLaunchSpec parseTorcsLaunchSpec(const std::string& text);

}  // namespace bamddpg
