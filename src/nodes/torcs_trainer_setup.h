// What trainer_node and evaluator_node need of TORCS beyond the settings (bamddpg/run_settings.h
// reads those): the environments over the bridges, the lap check, the Tables 4-6 drives.
#pragma once

#include <string>
#include <vector>

#include "bamddpg/learning/ensemble.h"
#include "bamddpg/run/run_settings.h"
#include "bamddpg/run/torcs_experiment.h"
#include "param_reader.h"

namespace bamddpg {
namespace nodes {

// Every subpolicy and the aggregate drive `steps` steps (Tables 4-6: 5000) of each track through
// the bridge in env0, or `laps` laps within them (0: the steps alone); writes table4.md /
// table4.json into `output_dir` (when not empty) and returns the Markdown.
std::string evaluateTorcsDrives(Ensemble& ensemble, ros::NodeHandle& nh, const TorcsTaskConfig& task,
                                const std::vector<std::string>& tracks, double step_timeout_s,
                                const std::string& output_dir, int steps, int laps);

}  // namespace nodes
}  // namespace bamddpg
