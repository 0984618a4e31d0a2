// A node's parameters from its private namespace, read through the core's SettingsReader (the
// same checks and messages the tools give for config/*.yaml).
//
// Every setting comes from config/*.yaml through the launch file: a missing parameter is an
// error, never a default hidden in code.
#pragma once

#include <ros/ros.h>

#include <memory>
#include <string>
#include <vector>

#include "bamddpg/util/settings.h"

namespace bamddpg {
namespace nodes {

using ParamError = SettingsError;

// ROS parameters under a node handle's namespace as a SettingsSource.
class RosParamSource : public SettingsSource {
 public:
  explicit RosParamSource(const ros::NodeHandle& nh) : nh_(nh) {}
  bool read(const std::string& key, bool& out) const override { return get(key, out); }
  bool read(const std::string& key, int& out) const override { return get(key, out); }
  bool read(const std::string& key, double& out) const override { return get(key, out); }
  bool read(const std::string& key, std::string& out) const override { return get(key, out); }
  bool read(const std::string& key, std::vector<int>& out) const override { return get(key, out); }
  bool read(const std::string& key, std::vector<double>& out) const override { return get(key, out); }
  // A string is a list of one or more comma-separated items (a launch argument: track:=a,b).
  bool read(const std::string& key, std::vector<std::string>& out) const override {
    std::string text;
    if (nh_.getParam(key, text)) {
      out = settingItems(text);
      return true;
    }
    return get(key, out);
  }
  std::string describe(const std::string& key) const override { return "parameter " + nh_.resolveName(key); }

 private:
  template <typename T>
  bool get(const std::string& key, T& out) const {
    if (!nh_.hasParam(key)) return false;
    if (!nh_.getParam(key, out)) throw SettingsError(describe(key) + " has the wrong type");
    return true;
  }
  ros::NodeHandle nh_;
};

class ParamReader : public SettingsReader {
 public:
  explicit ParamReader(const ros::NodeHandle& private_nh)
      : SettingsReader(std::make_shared<RosParamSource>(private_nh)) {}
};

// Runs a node's body with its public and private node handles and turns an error (a missing or
// invalid parameter, a bad checkpoint) into ROS_FATAL and exit code 1. The handles outlive the
// catch on purpose: once the last one is gone ROS is shut down and rosconsole drops errors.
template <typename Body>
int runNode(const char* node, Body&& body) {
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    return body(nh, private_nh);
  } catch (const std::exception& e) {
    ROS_FATAL("%s: %s", node, e.what());
    return 1;
  }
}

}  // namespace nodes
}  // namespace bamddpg
