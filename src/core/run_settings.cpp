#include "bamddpg/run_settings.h"

#include <charconv>

namespace bamddpg {

namespace {

// Numbers as the shortest text that reads back to the same double, whatever the locale.
std::string number(double v) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
  return std::string(buffer, result.ptr);
}

std::string sizes(const std::vector<int>& layers) {
  std::string out = "[";
  for (size_t i = 0; i < layers.size(); ++i) out += (i ? ", " : "") + std::to_string(layers[i]);
  return out + "]";
}

void learning(SettingsList& s, const EnsembleConfig& e, const ReplayConfig& r, const TrainConfig& t) {
  const DdpgConfig& m = e.member;
  s.insert(s.end(), {{"members", std::to_string(e.members)},
                     {"episodes", std::to_string(t.episodes)},
                     {"seed", std::to_string(e.seed)},
                     {"threads", std::to_string(e.threads)},
                     {"actor_hidden", sizes(m.actor_hidden)},
                     {"critic_hidden", sizes(m.critic_hidden)},
                     {"actor_learning_rate", number(m.actor_optimizer.learning_rate)},
                     {"critic_learning_rate", number(m.critic_optimizer.learning_rate)},
                     {"gamma", number(m.gamma)},
                     {"tau", number(m.tau)},
                     {"batch_size", std::to_string(m.batch_size)},
                     {"actor_preactivation_penalty", number(m.actor_preactivation_penalty)},
                     {"twin_critics", m.twin_critics ? "true" : "false"},
                     {"target_noise", number(m.target_noise)},
                     {"target_noise_clip", number(m.target_noise_clip)},
                     {"policy_delay", std::to_string(m.policy_delay)},
                     {"replay_capacity", std::to_string(r.capacity)},
                     {"subsample_ratio", number(r.subsample_ratio)},
                     {"warmup_transitions", std::to_string(t.warmup_transitions)},
                     {"updates_per_step", std::to_string(t.updates_per_step)},
                     {"noise_decay", number(t.noise_decay)},
                     {"min_noise_scale", number(t.min_noise_scale)}});
}

}  // namespace

SettingsList torcsSettings(const TorcsExperimentConfig& c) {
  SettingsList s{{"task", "torcs"}};
  learning(s, c.ensemble, c.replay, c.train);
  const char* actions[] = {"steer", "throttle", "brake"};
  for (size_t d = 0; d < c.train.noise.size() && d < 3; ++d) {
    const std::string key = std::string("noise_") + actions[d] + "_";
    s.insert(s.end(), {{key + "theta", number(c.train.noise[d].theta)},
                       {key + "mu", number(c.train.noise[d].mu)},
                       {key + "sigma", number(c.train.noise[d].sigma)}});
  }
  const TorcsTaskConfig& task = c.environment.task;
  s.insert(s.end(), {{"brake_keep_probability", number(c.train.gate_keep_probability)},
                     {"reward_scale", number(task.reward_scale)},
                     {"reward_alpha", number(task.reward.alpha)},
                     {"reward_beta", number(task.reward.beta)},
                     {"max_steps", std::to_string(task.episode.max_steps)},
                     {"no_progress_steps", std::to_string(task.episode.no_progress_steps)},
                     {"min_progress", number(task.episode.min_progress)},
                     {"action_repeat", std::to_string(task.action_repeat)},
                     {"brake_mapping", brakeMappingName(task.brake_mapping)},
                     {"track", c.environment.race.track}});
  return s;
}

SettingsList armSettings(const ArmExperimentConfig& c) {
  SettingsList s{{"task", "arm"}};
  learning(s, c.ensemble, c.replay, c.train);
  const OuParams& noise = c.train.noise.front();
  s.insert(s.end(), {{"noise_theta", number(noise.theta)},
                     {"noise_sigma", number(noise.sigma)},
                     {"noise_dt", number(noise.dt)},
                     {"eval_episodes", std::to_string(c.eval_episodes)},
                     {"eval_seed", std::to_string(c.eval_seed)}});
  return s;
}

std::string settingsYaml(const SettingsList& settings, const std::string& written_by) {
  std::string out = "# The settings this run trained with (" + written_by + "), under config/*.yaml's keys.\n";
  for (const auto& [key, value] : settings) out += key + ": " + value + "\n";
  return out;
}

}  // namespace bamddpg
