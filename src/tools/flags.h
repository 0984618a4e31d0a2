// A small command-line flag reader for the ROS-free tools: --name value and --switch.
#pragma once

#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace bamddpg {
namespace tools {

class Flags {
 public:
  // `switches` are flags without a value. Throws std::invalid_argument on a malformed command line.
  Flags(int argc, char** argv, std::set<std::string> switches)
      : Flags(std::vector<std::string>(argv + 1, argv + argc), std::move(switches)) {}
  // The arguments after the program's name.
  Flags(const std::vector<std::string>& args, std::set<std::string> switches) : switches_(std::move(switches)) {
    for (size_t i = 0; i < args.size(); ++i) {
      const std::string& arg = args[i];
      if (arg.rfind("--", 0) != 0) throw std::invalid_argument("unexpected argument '" + arg + "'");
      const std::string name = arg.substr(2);
      if (switches_.count(name)) {
        values_[name] = "1";
      } else if (i + 1 < args.size()) {
        values_[name] = args[++i];
      } else {
        throw std::invalid_argument("--" + name + " needs a value");
      }
    }
  }

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  bool isSwitch(const std::string& name) const { return switches_.count(name) > 0; }

  // The names of the flags given, in name order.
  std::vector<std::string> given() const {
    std::vector<std::string> names;
    for (const auto& entry : values_) names.push_back(entry.first);
    return names;
  }

  std::string text(const std::string& name, const std::string& fallback) {
    used_.insert(name);
    auto it = values_.find(name);
    return it == values_.end() ? fallback : it->second;
  }

  template <typename T>
  T number(const std::string& name, T fallback) {
    const std::string value = text(name, "");
    if (value.empty()) return fallback;
    std::istringstream in(value);
    T parsed;
    if (!(in >> parsed) || !in.eof()) throw std::invalid_argument("--" + name + " '" + value + "' is not a number");
    return parsed;
  }

  bool flag(const std::string& name) {
    used_.insert(name);
    return has(name);
  }

  // Throws for any flag given on the command line that no call asked for (a typo).
  void rejectUnknown() const {
    for (const auto& entry : values_) {
      if (!used_.count(entry.first)) throw std::invalid_argument("unknown flag --" + entry.first);
    }
  }

 private:
  std::set<std::string> switches_;
  std::map<std::string, std::string> values_;
  std::set<std::string> used_;
};

// A tool's main: runs `run`, and turns an exception into "<name>: error: ..." (plus `usage`)
// on stderr and exit code 2.
template <typename Run>
int runTool(const char* name, int argc, char** argv, Run&& run, const char* usage = "") {
  try {
    return run(argc, argv);
  } catch (const std::invalid_argument& e) {  // a bad command line or setting: show how to call
    std::cerr << name << ": error: " << e.what() << "\n" << usage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace tools
}  // namespace bamddpg
