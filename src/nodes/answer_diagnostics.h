// Diagnostics of a node that answers messages (the inference nodes, the arm simulator), published
// once a second on /diagnostics under the node's name: how many messages it answered and refused,
// the answers per second since the last report, and how long an answer took (mean and max since
// then). Wall time: a node under use_sim_time may answer before /clock moves.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>

#include <algorithm>
#include <string>

namespace bamddpg {
namespace nodes {

class AnswerDiagnostics {
 public:
  // `what` names the messages ("packets", "observations", "commands"); `task` the status.
  AnswerDiagnostics(ros::NodeHandle& nh, const std::string& task, const std::string& what) : what_(what) {
    updater_.setHardwareID("none");
    updater_.add(task, this, &AnswerDiagnostics::diagnose);
    // force_update: update() waits on ros::Time, which stands still between lockstep steps.
    timer_ =
        nh.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.force_update(); });
  }

  // One answer, `seconds` after its message arrived (negative: not timed).
  void answered(double seconds = -1.0) {
    ++answered_;
    if (seconds < 0.0) return;
    ++timed_;
    latency_sum_ += seconds;
    latency_max_ = std::max(latency_max_, seconds);
  }
  void refused() { ++refused_; }

 private:
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
    const ros::WallTime now = ros::WallTime::now();
    const double interval = last_report_.isZero() ? 0.0 : (now - last_report_).toSec();
    status.add(what_ + " answered", answered_);
    status.add(what_ + " refused", refused_);
    status.add(what_ + " per second", interval > 0.0 ? (answered_ - answered_at_report_) / interval : 0.0);
    if (timed_ > 0) {
      status.add("answer latency mean (ms)", 1000.0 * latency_sum_ / timed_);
      status.add("answer latency max (ms)", 1000.0 * latency_max_);
    }
    if (answered_ == 0) {
      status.summary(diagnostic_msgs::DiagnosticStatus::OK, "waiting for " + what_);
    } else if (refused_ > refused_at_report_) {
      status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "refused " + what_ + " since the last report");
    } else {
      status.summary(diagnostic_msgs::DiagnosticStatus::OK, "answering");
    }
    last_report_ = now;
    answered_at_report_ = answered_;
    refused_at_report_ = refused_;
    timed_ = 0;
    latency_sum_ = latency_max_ = 0.0;
  }

  std::string what_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer timer_;
  // Callbacks and the timer share the node's single spinner thread: no locking needed.
  unsigned long answered_ = 0, refused_ = 0, answered_at_report_ = 0, refused_at_report_ = 0, timed_ = 0;
  double latency_sum_ = 0.0, latency_max_ = 0.0;
  ros::WallTime last_report_;
};

}  // namespace nodes
}  // namespace bamddpg
