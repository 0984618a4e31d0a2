#include "bamddpg/train.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace bamddpg {

void TrainConfig::validate() const {
  if (episodes < 0) throw std::invalid_argument("train: episodes must be >= 0");
  if (first_episode < 0) throw std::invalid_argument("train: first_episode must be >= 0");
  if (warmup_transitions < 1) throw std::invalid_argument("train: warmup_transitions must be >= 1");
  if (updates_per_step < 1) throw std::invalid_argument("train: updates_per_step must be >= 1");
  if (noise.empty()) throw std::invalid_argument("train: noise needs at least one OU parameter set");
  if (!(noise_decay > 0.0 && noise_decay <= 1.0)) throw std::invalid_argument("train: noise_decay must be in (0, 1]");
  if (!(min_noise_scale >= 0.0 && min_noise_scale <= 1.0)) {
    throw std::invalid_argument("train: min_noise_scale must be in [0, 1]");
  }
  if (gated_dimension < -1) throw std::invalid_argument("train: gated_dimension must be -1 (off) or an action index");
  if (!(gate_keep_probability >= 0.0 && gate_keep_probability <= 1.0)) {
    throw std::invalid_argument("train: gate_keep_probability must be in [0, 1]");
  }
  if (!(gate_released_value >= -1.0 && gate_released_value <= 1.0)) {
    throw std::invalid_argument("train: gate_released_value must be in [-1, 1]");
  }
}

int actingMember(int episode, int environment, int members, int environments) {
  return environments == 1 ? episode % members : environment;
}

namespace {

std::vector<OuParams> noiseFor(const TrainConfig& config, int action_size, double scale) {
  std::vector<OuParams> params;
  for (int d = 0; d < action_size; ++d) {
    OuParams p = config.noise.size() == 1 ? config.noise.front() : config.noise.at(static_cast<size_t>(d));
    p.sigma *= scale;
    params.push_back(p);
  }
  return params;
}

bool finiteTransition(const StepResult& result, const Vector& next_state) {
  return std::isfinite(result.reward) && next_state.allFinite();
}

// One environment's episode in progress.
struct Rollout {
  Environment* env;
  Vector state, action, next_state;
  EpisodeRecord record;
  bool running = false;
};

}  // namespace

void trainBamddpg(Ensemble& ensemble, CentralReplay& replay, const std::vector<Environment*>& environments,
                  const TrainConfig& config, const EpisodeCallback& on_episode) {
  config.validate();
  const int n_env = static_cast<int>(environments.size());
  if (n_env < 1) throw std::invalid_argument("train: no environment");
  if (n_env > 1 && n_env != ensemble.size()) {
    throw std::invalid_argument("train: " + std::to_string(n_env) + " environments for " +
                                std::to_string(ensemble.size()) + " members (several environments need one per member)");
  }
  if (config.noise.size() != 1 && static_cast<int>(config.noise.size()) != ensemble.actionSize()) {
    throw std::invalid_argument("train: noise has " + std::to_string(config.noise.size()) +
                                " parameter sets for " + std::to_string(ensemble.actionSize()) + " action dimensions");
  }
  if (config.gated_dimension >= ensemble.actionSize()) {
    throw std::invalid_argument("train: gated_dimension " + std::to_string(config.gated_dimension) +
                                " is not one of the " + std::to_string(ensemble.actionSize()) + " action dimensions");
  }
  for (Environment* env : environments) {
    if (env->stateSize() != ensemble.stateSize() || env->actionSize() != ensemble.actionSize()) {
      throw std::invalid_argument("train: an environment's state or action size differs from the ensemble's");
    }
  }

  const auto start = std::chrono::steady_clock::now();
  const uint64_t noise_seed = deriveSeed(config.seed, 1000);
  std::vector<Rollout> rollouts(static_cast<size_t>(n_env));
  for (int k = 0; k < n_env; ++k) {
    Rollout& r = rollouts[static_cast<size_t>(k)];
    r.env = environments[static_cast<size_t>(k)];
    r.state = Vector::Zero(ensemble.stateSize());
    r.next_state = r.state;
    r.action = Vector::Zero(ensemble.actionSize());
  }
  long total_steps = 0;
  std::vector<int> finished;  // environments whose episode ended in this step
  double noise_scale = std::max(std::pow(config.noise_decay, config.first_episode), config.min_noise_scale);

  for (int episode = config.first_episode; episode < config.first_episode + config.episodes; ++episode) {
    // A fresh Ornstein-Uhlenbeck process for this episode, one per environment, drawing from the
    // episode's own stream: a run in chunks (first_episode) explores exactly as one run does.
    Rng noise_rng(deriveSeed(noise_seed, static_cast<uint64_t>(episode)));
    std::vector<OuNoise> noise(static_cast<size_t>(n_env), OuNoise(noiseFor(config, ensemble.actionSize(), noise_scale)));
    std::uniform_real_distribution<double> gate_draw(0.0, 1.0);
    // #Env == 1: the members take turns; #Env > 1: member k is bound to environment k.
    for (int k = 0; k < n_env; ++k) {
      Rollout& r = rollouts[static_cast<size_t>(k)];
      r.record = EpisodeRecord{};
      r.record.episode = episode;
      r.record.environment = k;
      r.record.member = actingMember(episode, k, ensemble.size(), n_env);
      r.record.noise_scale = noise_scale;
      r.env->reset(deriveSeed(config.seed, (static_cast<uint64_t>(episode) << 8) + static_cast<uint64_t>(k)), r.state.data());
      r.running = true;
    }
    for (bool any_running = true; any_running;) {
      any_running = false;
      for (int k = 0; k < n_env; ++k) {
        Rollout& r = rollouts[static_cast<size_t>(k)];
        if (!r.running) continue;
        // a_t = mu_i(s_t) + N_t, kept inside the action bounds.
        ensemble.act(r.record.member, r.state.data(), r.action.data());
        r.action = (r.action + noise[static_cast<size_t>(k)].sample(noise_rng)).cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
        // Drawn only when the gate can close, so runs without it keep their noise streams.
        if (config.gated_dimension >= 0 && config.gate_keep_probability < 1.0 &&
            gate_draw(noise_rng) >= config.gate_keep_probability) {
          r.action[config.gated_dimension] = static_cast<Scalar>(config.gate_released_value);
        }
        StepResult result = r.env->step(r.action.data(), r.next_state.data());
        if (finiteTransition(result, r.next_state)) {
          // Store (s_t, a_t, r_t, s_t+1) in R.
          replay.store(TransitionView{r.state.data(), r.action.data(), result.reward, r.next_state.data(), result.terminal});
        } else {
          // A simulator (or a message) that hands out NaN or inf must not poison every member's
          // critic through the shared buffer: the transition is refused and the episode cut.
          std::fprintf(stderr, "train: episode %d, step %d: a non-finite state or reward was refused; the episode "
                       "ends there\n", episode, r.record.steps + 1);
          result = StepResult{};
          result.truncated = true;
          r.next_state = r.state;
        }
        std::swap(r.state, r.next_state);
        ++r.record.steps;
        ++total_steps;
        r.record.total_reward += result.reward;
        if (result.done()) {
          r.running = false;
          r.record.success = result.success;
          r.record.total_steps = total_steps;
          r.record.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          finished.push_back(k);
        }
        any_running = any_running || r.running;
      }
      // Update w_i, theta_i, w'_i, theta'_i of every member (eq. 4-6), the next to act first.
      if (replay.size() >= config.warmup_transitions) {
        for (int u = 0; u < config.updates_per_step; ++u) ensemble.updateAll(replay, rollouts.front().record.member);
      }
      // After the step's updates: a checkpoint the callback saves after episode k then holds what
      // a run of k episodes ends with.
      for (int k : finished) {
        if (on_episode) on_episode(rollouts[static_cast<size_t>(k)].record);
      }
      finished.clear();
    }
    noise_scale = std::max(noise_scale * config.noise_decay, config.min_noise_scale);
  }
}

PolicyScore evaluatePolicy(Ensemble& ensemble, Environment& environment, int policy, int episodes, uint64_t seed) {
  if (episodes < 1) throw std::invalid_argument("evaluate: episodes must be >= 1");
  if (policy < 0 || policy > ensemble.size()) throw std::invalid_argument("evaluate: no policy " + std::to_string(policy));
  const bool aggregate = policy == ensemble.size();
  Vector state(ensemble.stateSize()), next(ensemble.stateSize()), action(ensemble.actionSize());
  PolicyScore score;
  score.name = aggregate ? "aggregated" : "subpolicy " + std::to_string(policy + 1);
  score.episodes = episodes;
  long steps = 0;
  for (int e = 0; e < episodes; ++e) {
    environment.reset(deriveSeed(seed, static_cast<uint64_t>(e)), state.data());
    for (bool done = false; !done;) {
      if (aggregate) {
        ensemble.aggregateAct(state.data(), action.data());
      } else {
        ensemble.act(policy, state.data(), action.data());
      }
      const StepResult result = environment.step(action.data(), next.data());
      score.total_reward += result.reward;
      ++steps;
      std::swap(state, next);
      done = result.done();
      if (result.success) ++score.successes;
    }
  }
  score.average_reward = score.total_reward / episodes;
  score.average_steps = static_cast<double>(steps) / episodes;
  return score;
}

std::vector<PolicyScore> evaluatePolicies(Ensemble& ensemble, Environment& environment, int episodes, uint64_t seed) {
  std::vector<PolicyScore> scores;
  for (int p = 0; p <= ensemble.size(); ++p) scores.push_back(evaluatePolicy(ensemble, environment, p, episodes, seed));
  return scores;
}

std::string scoresMarkdown(const std::vector<PolicyScore>& scores) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2);
  out << "| policy | episodes | total reward | average reward | successes | average steps |\n";
  out << "| --- | ---: | ---: | ---: | ---: | ---: |\n";
  for (const PolicyScore& s : scores) {
    out << "| " << s.name << " | " << s.episodes << " | " << s.total_reward << " | " << s.average_reward << " | "
        << s.successes << " | " << s.average_steps << " |\n";
  }
  return out.str();
}

std::string scoresJson(const std::vector<PolicyScore>& scores) {
  std::ostringstream out;
  out << std::setprecision(10);
  out << "{\"policies\": [";
  for (size_t i = 0; i < scores.size(); ++i) {
    const PolicyScore& s = scores[i];
    out << (i ? ", " : "") << "{\"name\": \"" << s.name << "\", \"episodes\": " << s.episodes
        << ", \"total_reward\": " << s.total_reward << ", \"average_reward\": " << s.average_reward
        << ", \"successes\": " << s.successes << ", \"average_steps\": " << s.average_steps << "}";
  }
  out << "]}\n";
  return out.str();
}

}  // namespace bamddpg
