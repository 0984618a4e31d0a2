#include "bamddpg/torcs_experiment.h"

#include <iomanip>
#include <sstream>

#include "bamddpg/text_file.h"

namespace bamddpg {

TorcsExperimentConfig defaultTorcsExperiment() {
  TorcsExperimentConfig c;
  c.ensemble.members = 3;
  DdpgConfig& m = c.ensemble.member;
  m.state_size = kTorcsStateSize;
  m.action_size = kTorcsActionSize;
  m.actor_hidden = {128, 128};
  m.critic_hidden = {128, 128};
  m.actor_output = Activation::kTanh;
  m.actor_optimizer.learning_rate = 1e-4;
  m.critic_optimizer.learning_rate = 1e-3;
  m.gamma = 0.99;
  m.tau = 0.005;
  m.batch_size = 64;
  // Without it members drift into saturated actions (every tanh output at +-1) and never return.
  m.actor_preactivation_penalty = 0.01;
  c.replay.capacity = 100000;
  c.replay.subsample_ratio = 0.5;
  c.train.episodes = 300;
  c.train.warmup_transitions = 1000;
  // Per action (steer, throttle, brake in the actor's [-1, 1]): steering explores around straight
  // ahead, throttle around 0.8, the brake mostly released; a car that brakes as often as it
  // accelerates never moves, and learns nothing.
  c.train.noise = {OuParams{0.6, 0.0, 0.3, 1.0}, OuParams{1.0, 0.6, 0.1, 1.0}, OuParams{1.0, -0.9, 0.05, 1.0}};
  c.train.noise_decay = 0.99;
  c.train.min_noise_scale = 0.1;
  TorcsEnvironmentConfig& e = c.environment;
  e.race.track = "road/aalborg";
  e.race.laps = 10;  // the step limit ends a training episode, not the race
  e.task.action_repeat = 4;
  e.task.reward_scale = 0.0025;  // about 1 per step at 100 km/h along the axis
  e.task.episode.max_steps = 5000;
  e.task.episode.no_progress_steps = 100;
  return c;
}

TorcsTaskConfig evaluationTask(const TorcsTaskConfig& training) {
  TorcsTaskConfig t = training;
  t.reward_scale = 1.0;
  t.episode.end_on_lap = true;
  return t;
}

TorcsEnvironmentConfig evaluationRace(const TorcsEnvironmentConfig& training, const std::string& track) {
  TorcsEnvironmentConfig e = training;
  e.race.track = track;
  e.race.laps = 1;
  e.task = evaluationTask(training.task);
  return e;
}

std::vector<std::string> paperTracks() { return {"road/aalborg", "road/g-track-1", "road/g-track-2"}; }

std::vector<LapResult> evaluateLaps(Ensemble& ensemble, const std::vector<std::string>& tracks,
                                    const std::function<Environment&(const std::string&)>& race_on) {
  std::vector<LapResult> results;
  for (const std::string& track : tracks) {
    Environment& race = race_on(track);
    for (const PolicyScore& s : evaluatePolicies(ensemble, race, 1, 1)) results.push_back({track, s});
  }
  return results;
}

std::string writeLapTables(const std::vector<LapResult>& results, const std::string& dir) {
  const std::string table = lapTableMarkdown(results);
  if (!dir.empty()) {
    writeTextFile(dir + "/table4.md", table);
    writeTextFile(dir + "/table4.json", lapTableJson(results));
  }
  return table;
}

std::string lapTableMarkdown(const std::vector<LapResult>& results) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1);
  out << "| track | policy | steps | total reward | lap completed |\n| --- | --- | ---: | ---: | --- |\n";
  for (const LapResult& r : results) {
    out << "| " << r.track << " | " << r.score.name << " | " << std::setprecision(0) << r.score.average_steps
        << std::setprecision(1) << " | " << r.score.total_reward << " | " << (r.score.successes > 0 ? "yes" : "no")
        << " |\n";
  }
  return out.str();
}

std::string lapTableJson(const std::vector<LapResult>& results) {
  std::ostringstream out;
  out << std::setprecision(10) << "{\"laps\": [";
  for (size_t i = 0; i < results.size(); ++i) {
    const LapResult& r = results[i];
    out << (i ? ", " : "") << "{\"track\": \"" << r.track << "\", \"policy\": \"" << r.score.name
        << "\", \"steps\": " << r.score.average_steps << ", \"total_reward\": " << r.score.total_reward
        << ", \"lap_completed\": " << (r.score.successes > 0 ? "true" : "false") << "}";
  }
  out << "]}\n";
  return out.str();
}

}  // namespace bamddpg
