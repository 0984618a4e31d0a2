// A training tool's run directory keeps the flags the run started with (command_line.txt, one
// per line), so that `--resume DIR` goes on with exactly those settings.
#pragma once

#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bamddpg/util/text_file.h"
#include "flags.h"

namespace bamddpg {
namespace tools {

constexpr const char* kCommandLine = "command_line.txt";

struct RunCommandLine {
  std::vector<std::string> args;  // the run's flags: as given, or read back from its directory
  std::string resume;             // the directory to go on from (empty: a new run)
};

// With `--resume DIR` among `args`, the flags are DIR's, plus those of `may_change` given again
// (values that do not change the results, such as ports); any other flag is refused.
inline RunCommandLine runCommandLine(const std::vector<std::string>& args, const std::set<std::string>& switches,
                                     const std::set<std::string>& may_change = {}) {
  RunCommandLine line{args, ""};
  Flags first(args, switches);
  line.resume = first.text("resume", "");
  if (line.resume.empty()) return line;
  std::vector<std::string> changed;
  for (const std::string& name : may_change) {
    if (first.has(name)) changed.insert(changed.end(), {"--" + name, first.text(name, "")});
  }
  if (args.size() != 2 + changed.size()) {
    std::string allowed;
    for (const std::string& name : may_change) allowed += " --" + name;
    throw std::invalid_argument("--resume DIR takes no other flag" + (allowed.empty() ? "" : " than" + allowed) +
                                " (the run keeps its own)");
  }
  std::istringstream in(readTextFile(line.resume + "/" + kCommandLine));
  line.args.clear();
  for (std::string arg; std::getline(in, arg);) line.args.push_back(arg);
  line.args.insert(line.args.end(), changed.begin(), changed.end());
  return line;
}

inline void saveCommandLine(const std::string& directory, const std::vector<std::string>& args) {
  std::string lines;
  for (const std::string& arg : args) lines += arg + "\n";
  writeTextFile(directory + "/" + kCommandLine, lines);
}

}  // namespace tools
}  // namespace bamddpg
