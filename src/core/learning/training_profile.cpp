#include "bamddpg/learning/training_profile.h"

#include <algorithm>
#include <cstdio>
#include <utility>
#include <vector>

namespace bamddpg {

double TrainingProfile::accountedSeconds() const {
  return race_starts_s + environment_steps_s + update_wait_s + acting_s + storing_s + staging_s + episode_ends_s +
         validation_s + checkpoints_s;
}

std::string profileKeyValues(const TrainingProfile& p, double wall_s, const WorkerTimes& workers) {
  const double wall = std::max(wall_s, 1e-9);
  std::string out;
  char line[128];
  auto add = [&](const char* key, const char* format, double value) {
    std::snprintf(line, sizeof(line), "%s: ", key);
    out += line;
    std::snprintf(line, sizeof(line), format, value);
    out += line;
    out += '\n';
  };
  add("steps", "%.0f", static_cast<double>(p.steps));
  add("wall_s", "%.2f", wall_s);
  add("steps_per_s", "%.1f", p.steps / wall);
  const std::vector<std::pair<const char*, double>> parts{
      {"share_race_starts", p.race_starts_s},   {"share_environment_steps", p.environment_steps_s},
      {"share_update_wait", p.update_wait_s},   {"share_acting", p.acting_s},
      {"share_storing", p.storing_s},           {"share_staging", p.staging_s},
      {"share_episode_ends", p.episode_ends_s}, {"share_validation", p.validation_s},
      {"share_checkpoints", p.checkpoints_s},   {"share_other", std::max(0.0, wall_s - p.accountedSeconds())}};
  for (const auto& [key, seconds] : parts) add(key, "%.4f", seconds / wall);
  add("time_outside_updates", "%.4f", std::max(0.0, 1.0 - workers.learning_s / wall));
  add("worker_busy", "%.4f", workers.busy_s / (wall * std::max(workers.workers, 1)));
  const long updates = p.updates_ahead + p.updates_after_stores;
  add("updates_ahead_share", "%.4f", updates > 0 ? static_cast<double>(p.updates_ahead) / updates : 0.0);
  return out;
}

}  // namespace bamddpg
