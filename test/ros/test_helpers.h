// Helpers of the rostests: waiting in wall time (sim time stands still between lockstep steps), and
// (child_process.h) running a node as a child process to check how it starts or fails.
#pragma once

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>

#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "../common/child_process.h"

namespace bamddpg_test {

// Polls `done` until it holds or `seconds` of wall time have passed; returns its last value.
inline bool waitUntil(const std::function<bool()>& done, double seconds) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(seconds);
  while (!done() && ros::WallTime::now() < deadline) ros::WallDuration(0.005).sleep();
  return done();
}

// Every message on `topic` since construction, in order (callbacks from a spinner thread).
template <typename M>
class MessageLog {
 public:
  MessageLog(ros::NodeHandle& nh, const std::string& topic, uint32_t queue = 1000) {
    sub_ = nh.subscribe<M>(topic, queue, [this](const typename M::ConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      messages_.push_back(*m);
    });
  }
  size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_.size();
  }
  std::vector<M> messages() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_;
  }
  uint32_t publishers() const { return sub_.getNumPublishers(); }

 private:
  ros::Subscriber sub_;
  mutable std::mutex mutex_;
  std::vector<M> messages_;
};

// The latest values of the status whose name ends with `name` ("inference: Inference") on
// /diagnostics, or on `topic` (diagnostic_aggregator's /diagnostics_agg).
class DiagnosticsWatch {
 public:
  DiagnosticsWatch(ros::NodeHandle& nh, const std::string& name, const std::string& topic = "/diagnostics")
      : name_(name) {
    sub_ = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
        topic, 100, [this](const diagnostic_msgs::DiagnosticArray::ConstPtr& array) {
          for (const auto& status : array->status) {
            if (status.name.size() < name_.size() ||
                status.name.compare(status.name.size() - name_.size(), name_.size(), name_) != 0) {
              continue;
            }
            std::lock_guard<std::mutex> lock(mutex_);
            seen_ = true;
            for (const auto& kv : status.values) values_[kv.key] = kv.value;
          }
        });
  }
  // Whether the status has arrived.
  bool seen() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return seen_;
  }
  // The value of `key` once the status carried it ("" until then).
  std::string value(const std::string& key) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = values_.find(key);
    return it == values_.end() ? "" : it->second;
  }

 private:
  std::string name_;
  ros::Subscriber sub_;
  mutable std::mutex mutex_;
  bool seen_ = false;
  std::map<std::string, std::string> values_;
};

}  // namespace bamddpg_test
