// Reads a node's parameters from its private namespace and refuses missing or invalid ones.
//
// Every setting comes from config/*.yaml through the launch file: a missing parameter is an
// error, never a default hidden in code.
#pragma once

#include <ros/ros.h>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace bamddpg {
namespace nodes {

class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ParamReader {
 public:
  explicit ParamReader(const ros::NodeHandle& private_nh) : nh_(private_nh) {}

  // The value of ~name; throws ParamError when it is missing, of another type, or fails `valid`
  // (whose `rule` then completes the message "must be ...").
  template <typename T>
  T get(const std::string& name, const std::function<bool(const T&)>& valid = {}, const std::string& rule = "") const {
    T value;
    if (!nh_.getParam(name, value)) {
      throw ParamError("parameter " + nh_.resolveName(name) + " is missing or has the wrong type");
    }
    if (valid && !valid(value)) throw ParamError("parameter " + nh_.resolveName(name) + " must be " + rule);
    return value;
  }

  int positiveInt(const std::string& name) const {
    return get<int>(name, [](const int& v) { return v > 0; }, "a positive integer");
  }
  int nonNegativeInt(const std::string& name) const {
    return get<int>(name, [](const int& v) { return v >= 0; }, "an integer >= 0");
  }
  double positive(const std::string& name) const {
    return get<double>(name, [](const double& v) { return v > 0.0; }, "> 0");
  }
  double inRange(const std::string& name, double low, double high) const {
    return get<double>(name, [=](const double& v) { return v >= low && v <= high; },
                       "in [" + std::to_string(low) + ", " + std::to_string(high) + "]");
  }
  std::vector<int> layerSizes(const std::string& name) const {
    return get<std::vector<int>>(name,
                                 [](const std::vector<int>& v) {
                                   if (v.empty()) return false;
                                   for (int s : v) {
                                     if (s < 1) return false;
                                   }
                                   return true;
                                 },
                                 "a non-empty list of positive layer sizes");
  }

 private:
  ros::NodeHandle nh_;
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
