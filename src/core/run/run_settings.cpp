#include "bamddpg/run/run_settings.h"

#include <algorithm>

namespace bamddpg {

namespace {

bool inUnitInterval(const double& v) { return v > 0.0 && v <= 1.0; }

OuParams readNoise(const SettingsReader& settings, const std::string& prefix, double dt) {
  OuParams p;
  p.theta = settings.nonNegative(prefix + "theta");
  p.sigma = settings.nonNegative(prefix + "sigma");
  p.dt = dt;
  return p;
}

std::string sizes(const std::vector<int>& layers) {
  std::vector<std::string> items;
  for (int size : layers) items.push_back(std::to_string(size));
  return settingList(items);
}

template <size_t N>
std::string numbers(const std::array<double, N>& values) {
  return settingList(std::vector<double>(values.begin(), values.end()));
}

// One track as itself (as settings files have always held it), several as a list.
std::string tracks(const TorcsEnvironmentConfig& training) {
  const std::vector<std::string> all = trainingTracks(training);
  return all.size() == 1 ? all.front() : settingList(all);
}

void learning(SettingsList& s, const EnsembleConfig& e, const ReplayConfig& r, const TrainConfig& t) {
  const DdpgConfig& m = e.member;
  s.insert(s.end(), {{"members", std::to_string(e.members)},
                     {"episodes", std::to_string(t.episodes)},
                     {"seed", std::to_string(e.seed)},
                     {"threads", std::to_string(e.threads)},
                     {"actor_hidden", sizes(m.actor_hidden)},
                     {"critic_hidden", sizes(m.critic_hidden)},
                     {"actor_learning_rate", settingText(m.actor_optimizer.learning_rate)},
                     {"critic_learning_rate", settingText(m.critic_optimizer.learning_rate)},
                     {"gamma", settingText(m.gamma)},
                     {"tau", settingText(m.tau)},
                     {"batch_size", std::to_string(m.batch_size)},
                     {"actor_preactivation_penalty", settingText(m.actor_preactivation_penalty)},
                     {"actor_smoothness", settingText(m.actor_smoothness)},
                     {"twin_critics", m.twin_critics ? "true" : "false"},
                     {"target_noise", settingText(m.target_noise)},
                     {"target_noise_clip", settingText(m.target_noise_clip)},
                     {"policy_delay", std::to_string(m.policy_delay)},
                     {"policy_average_rate", settingText(m.policy_average_rate)},
                     {"replay_capacity", std::to_string(r.capacity)},
                     {"subsample_ratio", settingText(r.subsample_ratio)},
                     {"warmup_transitions", std::to_string(t.warmup_transitions)},
                     {"updates_per_step", std::to_string(t.updates_per_step)},
                     {"n_step", std::to_string(t.n_step)},
                     {"noise_decay", settingText(t.noise_decay)},
                     {"min_noise_scale", settingText(t.min_noise_scale)}});
}

// brake_mapping, pedals
PedalMapping readPedals(const SettingsReader& settings) {
  PedalMapping p;
  p.brake = brakeMappingFromName(settings.oneOf("brake_mapping", {"affine", "positive_part"}));
  p.pedals = pedalsFromName(settings.oneOf("pedals", {"both", "one_foot"}));
  return p;
}

}  // namespace

void readLearning(const SettingsReader& settings, EnsembleConfig& ensemble, ReplayConfig& replay, TrainConfig& train) {
  ensemble.members = settings.positiveInt("members");
  ensemble.threads = settings.nonNegativeInt("threads");
  ensemble.seed = static_cast<uint64_t>(settings.nonNegativeInt("seed"));
  DdpgConfig& m = ensemble.member;
  m.actor_hidden = settings.layerSizes("actor_hidden");
  m.critic_hidden = settings.layerSizes("critic_hidden");
  m.actor_optimizer.learning_rate = settings.positive("actor_learning_rate");
  m.critic_optimizer.learning_rate = settings.positive("critic_learning_rate");
  m.gamma = settings.inRange("gamma", 0.0, 1.0);
  m.tau = settings.get<double>("tau", inUnitInterval, "in (0, 1]");
  m.batch_size = settings.positiveInt("batch_size");
  m.actor_preactivation_penalty = settings.nonNegative("actor_preactivation_penalty");
  m.actor_smoothness = settings.nonNegative("actor_smoothness");
  m.twin_critics = settings.get<bool>("twin_critics");
  m.target_noise = settings.nonNegative("target_noise");
  m.target_noise_clip = settings.nonNegative("target_noise_clip");
  m.policy_delay = settings.positiveInt("policy_delay");
  m.policy_average_rate = settings.inRange("policy_average_rate", 0.0, 1.0);
  replay.capacity = settings.positiveInt("replay_capacity");
  replay.subsample_ratio = settings.get<double>("subsample_ratio", inUnitInterval, "in (0, 1] (m/n)");
  train.episodes = settings.nonNegativeInt("episodes");
  train.seed = ensemble.seed;
  train.warmup_transitions = settings.positiveInt("warmup_transitions");
  train.updates_per_step = settings.positiveInt("updates_per_step");
  train.n_step = settings.positiveInt("n_step");
  train.noise_decay = settings.get<double>("noise_decay", inUnitInterval, "in (0, 1]");
  train.min_noise_scale = settings.inRange("min_noise_scale", 0.0, 1.0);
  if (replay.capacity < m.batch_size) {
    throw SettingsError(settings.source().describe("replay_capacity") + " (" + std::to_string(replay.capacity) +
                        ") must be at least batch_size (" + std::to_string(m.batch_size) + ")");
  }
}

Gearbox readGearbox(const SettingsReader& settings) {
  const auto values = settings.get<std::vector<double>>(
      "gear_upshift_kmh", [](const std::vector<double>& v) { return v.size() == kScrUpshifts; }, "a list of 5 speeds");
  Gearbox gearbox;
  std::copy(values.begin(), values.end(), gearbox.upshifts.begin());
  if (!upshiftsValid(gearbox.upshifts)) {
    throw SettingsError(settings.source().describe("gear_upshift_kmh") + " must be finite, positive and ascending");
  }
  gearbox.downshift_margin = settings.nonNegative("gear_downshift_margin_kmh");
  return gearbox;
}

TorcsTaskConfig readTorcsPolicy(const SettingsReader& settings) {
  TorcsTaskConfig t = torcsExperimentShape().environment.task;
  t.action_repeat = settings.positiveInt("action_repeat");
  t.pedals = readPedals(settings);
  t.gearbox = readGearbox(settings);
  t.observe_previous_action = settings.get<bool>("observe_previous_action");
  const auto angles = settings.get<std::vector<double>>(
      "track_angles",
      [](const std::vector<double>& v) {
        std::array<double, kScrTrackSensors> a{};
        if (v.size() != a.size()) return false;
        std::copy(v.begin(), v.end(), a.begin());
        return trackAnglesValid(a);
      },
      "19 angles ascending in [-90, 90] degrees, the middle one 0");
  std::copy(angles.begin(), angles.end(), t.track_angles.begin());
  return t;
}

TorcsTaskConfig readTorcsTask(const SettingsReader& settings) {
  TorcsTaskConfig t = readTorcsPolicy(settings);
  t.reward.kind = torcsRewardKindFromName(settings.oneOf("reward", {"eq14", "progress", "distance"}));
  t.reward.center_penalty = settings.nonNegative("reward_center_penalty");
  t.reward_scale = settings.positive("reward_scale");
  t.reward.alpha = settings.positive("reward_alpha");
  t.reward.beta = settings.nonNegative("reward_beta");
  t.episode.max_steps = settings.positiveInt("max_steps");
  t.episode.no_progress_steps = settings.positiveInt("no_progress_steps");
  t.episode.min_progress = settings.nonNegative("min_progress");
  return t;
}

TorcsExperimentConfig readTorcsExperiment(const SettingsReader& settings) {
  TorcsExperimentConfig c = torcsExperimentShape();
  readLearning(settings, c.ensemble, c.replay, c.train);
  c.train.noise.clear();
  for (const char* action : {"steer", "throttle", "brake"}) {
    const std::string prefix = std::string("noise_") + action + "_";
    OuParams p = readNoise(settings, prefix, 1.0);
    p.mu = settings.inRange(prefix + "mu", -1.0, 1.0);
    c.train.noise.push_back(p);
  }
  c.train.gate_keep_probability = settings.inRange("brake_keep_probability", 0.0, 1.0);
  c.train.pulse_probability = settings.inRange("brake_pulse_probability", 0.0, 1.0);
  c.train.pulse_steps = settings.positiveInt("brake_pulse_steps");
  c.environment.task = readTorcsTask(settings);
  c.ensemble.member.state_size = c.environment.task.stateSize();
  return c;
}

ArmExperimentConfig readArmExperiment(const SettingsReader& settings) {
  ArmExperimentConfig c = armExperimentShape();
  readLearning(settings, c.ensemble, c.replay, c.train);
  c.train.noise = {readNoise(settings, "noise_", settings.positive("noise_dt"))};
  c.eval_episodes = settings.nonNegativeInt("eval_episodes");  // 0: no evaluation after training
  c.eval_seed = static_cast<uint64_t>(settings.nonNegativeInt("eval_seed"));
  return c;
}

SettingsList torcsSettings(const TorcsExperimentConfig& c) {
  SettingsList s{{"task", "torcs"}};
  learning(s, c.ensemble, c.replay, c.train);
  const char* actions[] = {"steer", "throttle", "brake"};
  for (size_t d = 0; d < c.train.noise.size() && d < 3; ++d) {
    const std::string key = std::string("noise_") + actions[d] + "_";
    s.insert(s.end(), {{key + "theta", settingText(c.train.noise[d].theta)},
                       {key + "mu", settingText(c.train.noise[d].mu)},
                       {key + "sigma", settingText(c.train.noise[d].sigma)}});
  }
  const TorcsTaskConfig& task = c.environment.task;
  s.insert(s.end(), {{"brake_keep_probability", settingText(c.train.gate_keep_probability)},
                     {"brake_pulse_probability", settingText(c.train.pulse_probability)},
                     {"brake_pulse_steps", std::to_string(c.train.pulse_steps)},
                     {"reward", torcsRewardKindName(task.reward.kind)},
                     {"reward_center_penalty", settingText(task.reward.center_penalty)},
                     {"reward_scale", settingText(task.reward_scale)},
                     {"reward_alpha", settingText(task.reward.alpha)},
                     {"reward_beta", settingText(task.reward.beta)},
                     {"max_steps", std::to_string(task.episode.max_steps)},
                     {"no_progress_steps", std::to_string(task.episode.no_progress_steps)},
                     {"min_progress", settingText(task.episode.min_progress)}});
  const SettingsList policy = torcsPolicySettings(task);
  s.insert(s.end(), policy.begin(), policy.end());
  s.push_back({"track", tracks(c.environment)});
  return s;
}

SettingsList torcsPolicySettings(const TorcsTaskConfig& task) {
  return {{"action_repeat", std::to_string(task.action_repeat)},
          {"brake_mapping", brakeMappingName(task.pedals.brake)},
          {"pedals", pedalsName(task.pedals.pedals)},
          {"observe_previous_action", task.observe_previous_action ? "true" : "false"},
          {"track_angles", numbers(task.track_angles)},
          {"gear_upshift_kmh", numbers(task.gearbox.upshifts)},
          {"gear_downshift_margin_kmh", settingText(task.gearbox.downshift_margin)}};
}

SettingsList armSettings(const ArmExperimentConfig& c) {
  SettingsList s{{"task", "arm"}};
  learning(s, c.ensemble, c.replay, c.train);
  const OuParams& noise = c.train.noise.front();
  s.insert(s.end(), {{"noise_theta", settingText(noise.theta)},
                     {"noise_sigma", settingText(noise.sigma)},
                     {"noise_dt", settingText(noise.dt)},
                     {"eval_episodes", std::to_string(c.eval_episodes)},
                     {"eval_seed", std::to_string(c.eval_seed)}});
  return s;
}

std::string settingsYaml(const SettingsList& settings, const std::string& written_by) {
  std::string out = "# The settings this run trained with (" + written_by + "), under config/*.yaml's keys.\n";
  for (const auto& [key, value] : settings) out += key + ": " + value + "\n";
  return out;
}

TextSettings textSettings(const SettingsList& settings, const std::string& origin) {
  TextSettings text;
  for (const auto& [key, value] : settings) text.set(key, value, origin);
  return text;
}

}  // namespace bamddpg
