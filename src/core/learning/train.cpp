#include "bamddpg/learning/train.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "bamddpg/learning/return_window.h"
#include "bamddpg/util/lockstep_threads.h"

namespace bamddpg {

void TrainConfig::validate() const {
  if (episodes < 0) throw std::invalid_argument("train: episodes must be >= 0");
  if (first_episode < 0) throw std::invalid_argument("train: first_episode must be >= 0");
  if (warmup_transitions < 1) throw std::invalid_argument("train: warmup_transitions must be >= 1");
  if (updates_per_step < 1) throw std::invalid_argument("train: updates_per_step must be >= 1");
  if (n_step < 1) throw std::invalid_argument("train: n_step must be >= 1");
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
  if (!(pulse_probability >= 0.0 && pulse_probability <= 1.0)) {
    throw std::invalid_argument("train: pulse_probability must be in [0, 1]");
  }
  if (pulse_steps < 1) throw std::invalid_argument("train: pulse_steps must be >= 1");
  if (!(pulse_value >= -1.0 && pulse_value <= 1.0))
    throw std::invalid_argument("train: pulse_value must be in [-1, 1]");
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

void checkArguments(const Ensemble& ensemble, const std::vector<Environment*>& environments,
                    const TrainConfig& config) {
  config.validate();
  const size_t n_env = environments.size();
  if (n_env < 1) throw std::invalid_argument("train: no environment");
  if (n_env > 1 && static_cast<int>(n_env) != ensemble.size()) {
    throw std::invalid_argument("train: " + std::to_string(n_env) + " environments for " +
                                std::to_string(ensemble.size()) +
                                " members (several environments need one per member)");
  }
  if (config.noise.size() != 1 && static_cast<int>(config.noise.size()) != ensemble.actionSize()) {
    throw std::invalid_argument("train: noise has " + std::to_string(config.noise.size()) + " parameter sets for " +
                                std::to_string(ensemble.actionSize()) + " action dimensions");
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
}

// One environment's episode in progress.
struct Rollout {
  int index = 0;  // the environment's
  Environment* env = nullptr;
  Vector state, action, next_state;
  Vector noise;                       // N_t of the next action
  bool brake_released = false;        // the gate of the next action is open
  int pulse_left = 0;                 // steps of the current pulse still to come, this one included
  ReturnWindow window{1, 0.0, 1, 1};  // the steps whose n-step transitions are not whole yet
  EpisodeRecord record;
  bool running = false;
};

std::vector<Rollout> makeRollouts(const Ensemble& ensemble, const std::vector<Environment*>& environments, int n_step) {
  std::vector<Rollout> rollouts(environments.size());
  for (size_t k = 0; k < environments.size(); ++k) {
    Rollout& r = rollouts[k];
    r.index = static_cast<int>(k);
    r.env = environments[k];
    r.state = Vector::Zero(ensemble.stateSize());
    r.next_state = r.state;
    r.action = Vector::Zero(ensemble.actionSize());
    r.noise = r.action;
    r.window = ReturnWindow(n_step, ensemble.config().member.gamma, ensemble.stateSize(), ensemble.actionSize());
  }
  return rollouts;
}

// The exploration of one episode: a fresh Ornstein-Uhlenbeck process per environment, drawing
// from the episode's own stream, so that a run in chunks (first_episode) explores exactly as one
// run does; and the gate and the pulses of one action dimension (TORCS's brake).
class Exploration {
 public:
  Exploration(const TrainConfig& config, int action_size, double noise_scale, uint64_t noise_seed, int episode,
              size_t environments)
      : config_(config),
        rng_(deriveSeed(noise_seed, static_cast<uint64_t>(episode))),
        noise_(environments, OuNoise(noiseFor(config, action_size, noise_scale))),
        pulse_probability_(config.pulse_probability * noise_scale) {}

  // N_t of environment r's next action and whether its gate closes, drawn from the episode's
  // stream: called in environment order, the draws do not depend on when each environment acts.
  void draw(Rollout& r) {
    r.noise = noise_[static_cast<size_t>(r.index)].sample(rng_);
    // Drawn only when the gate can close, so runs without it keep their noise streams.
    r.brake_released = config_.gated_dimension >= 0 && config_.gate_keep_probability < 1.0 &&
                       gate_draw_(rng_) >= config_.gate_keep_probability;
    if (r.pulse_left > 0) --r.pulse_left;
    if (r.pulse_left == 0 && config_.gated_dimension >= 0 && pulse_probability_ > 0.0 &&
        gate_draw_(rng_) < pulse_probability_) {
      r.pulse_left = config_.pulse_steps;
    }
  }

  // a_t = mu_i(s_t) + N_t, kept inside the action bounds. Touches only r and its member, so
  // environments bound to different members may act at the same time.
  void act(Ensemble& ensemble, Rollout& r) const {
    ensemble.actOnline(r.record.member, r.state.data(), r.action.data());
    r.action = (r.action + r.noise).cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
    if (r.pulse_left > 0) r.action[config_.gated_dimension] = static_cast<Scalar>(config_.pulse_value);
    if (r.brake_released) r.action[config_.gated_dimension] = static_cast<Scalar>(config_.gate_released_value);
  }

 private:
  const TrainConfig& config_;
  Rng rng_;
  std::vector<OuNoise> noise_;
  double pulse_probability_;
  std::uniform_real_distribution<double> gate_draw_{0.0, 1.0};
};

void startEpisode(Rollout& r, int episode, int members, int environments, double noise_scale, uint64_t seed) {
  r.record = EpisodeRecord{};
  r.record.episode = episode;
  r.record.environment = r.index;
  r.record.member = actingMember(episode, r.index, members, environments);
  r.record.noise_scale = noise_scale;
  r.pulse_left = 0;
  r.window.clear();
  r.env->reset(deriveSeed(seed, (static_cast<uint64_t>(episode) << 8) + static_cast<uint64_t>(r.index)),
               r.state.data());
  r.running = true;
}

bool finiteStep(const Rollout& r, const StepResult& result) {
  return std::isfinite(result.reward) && r.next_state.allFinite();
}

// A simulator (or a message) that hands out NaN or inf must not poison every member's critic
// through the shared buffer: such a step is not stored and the episode is cut before it, as if a
// time limit had ended it in s_t. Returns the step's result as the episode sees it.
StepResult cutBefore(Rollout& r) {
  std::fprintf(stderr, "train: episode %d, step %d: a non-finite state or reward was refused; the episode ends there\n",
               r.record.episode, r.record.steps + 1);
  r.next_state = r.state;
  StepResult cut;
  cut.truncated = true;
  return cut;
}

// s_t <- s_t+1 and the episode's record; true when the episode ended with this step.
bool advance(Rollout& r, const StepResult& result, long total_steps, std::chrono::steady_clock::time_point start) {
  std::swap(r.state, r.next_state);
  ++r.record.steps;
  r.record.total_reward += result.reward;
  if (!result.done()) return false;
  r.running = false;
  r.record.success = result.success;
  r.record.total_steps = total_steps;
  r.record.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return true;
}

// Takes a round's announcement back when the round ends by an exception (a simulator that died, a
// diverged update), so that the replay a run saves then is as it was before the round.
class AnnouncementGuard {
 public:
  explicit AnnouncementGuard(CentralReplay& replay) : replay_(replay) {}
  ~AnnouncementGuard() { replay_.withdrawAnnouncement(); }
  AnnouncementGuard(const AnnouncementGuard&) = delete;
  AnnouncementGuard& operator=(const AnnouncementGuard&) = delete;

 private:
  CentralReplay& replay_;
};

int countRunning(const std::vector<Rollout>& rollouts) {
  return static_cast<int>(std::count_if(rollouts.begin(), rollouts.end(), [](const Rollout& r) { return r.running; }));
}

// The transitions the next round stores: one per running environment whose next step makes its
// oldest pending step's n-step return whole (with one-step returns, every running one).
int countCompleting(const std::vector<Rollout>& rollouts) {
  return static_cast<int>(std::count_if(rollouts.begin(), rollouts.end(), [](const Rollout& r) {
    return r.running && r.window.completesWithNextStep();
  }));
}

// A round's updates of every member (updates_per_step each), submitted as early as the replay's
// announcement of the round's transitions allows: a member acting in this round right after its
// action (the update changes the actor it acts with), the others at once. An update whose
// minibatch draws one of the round's own transitions, and every later one of that member, waits
// for the stores. Each member's updates are the ones of the sequential order, so the results are.
class RoundUpdates {
 public:
  RoundUpdates(Ensemble& ensemble, const CentralReplay& replay, int per_member)
      : ensemble_(ensemble),
        replay_(replay),
        per_member_(per_member),
        submitted_(static_cast<size_t>(ensemble.size())) {}

  // A new round, whose updates run (the replay reaches the warm-up) or not.
  void begin(bool learns) {
    learns_ = learns;
    std::fill(submitted_.begin(), submitted_.end(), 0);
  }
  // Member i's updates that can go ahead; threads may call it at once for different members.
  void ahead(int member) {
    if (!learns_) return;
    int& submitted = submitted_[static_cast<size_t>(member)];
    while (submitted < per_member_ && ensemble_.updateAhead(member, replay_)) ++submitted;
  }
  // After the stores: the rest, in the sequential order (`first`, the next member to act, first).
  void rest(int first, TrainingProfile& time) {
    if (!learns_) return;
    for (int u = 0; u < per_member_; ++u) {
      for (int k = 0; k < ensemble_.size(); ++k) {
        const int i = (first + k) % ensemble_.size();
        if (u < submitted_[static_cast<size_t>(i)]) {
          ++time.updates_ahead;
        } else {
          ensemble_.update(i, replay_);
          ++time.updates_after_stores;
        }
      }
    }
  }

 private:
  Ensemble& ensemble_;
  const CentralReplay& replay_;
  int per_member_;
  std::vector<int> submitted_;
  bool learns_ = false;
};

// Runs body(k) for every environment, on a thread each when all of them allow it (steps:
// waitsOnASimulator, resets: resetsSideBySide), else in order on this thread. Each body touches
// only its own rollout, so the order does not matter. One set of threads serves both.
class EnvironmentTurns {
 public:
  explicit EnvironmentTurns(const std::vector<Rollout>& rollouts)
      : count_(static_cast<int>(rollouts.size())),
        steps_together_(all(rollouts, &Environment::waitsOnASimulator)),
        resets_together_(all(rollouts, &Environment::resetsSideBySide)) {
    if (steps_together_ || resets_together_) threads_ = std::make_unique<LockstepThreads>(count_);
  }
  void steps(const std::function<void(int)>& body) { run(body, steps_together_); }
  void resets(const std::function<void(int)>& body) { run(body, resets_together_); }
  // Whether steps() runs environment k on the loop's own thread.
  bool stepsOnLoopThread(int k) const { return !steps_together_ || k == 0; }

 private:
  static bool all(const std::vector<Rollout>& rollouts, bool (Environment::*allows)() const) {
    return rollouts.size() > 1 &&
           std::all_of(rollouts.begin(), rollouts.end(), [&](const Rollout& r) { return (r.env->*allows)(); });
  }
  void run(const std::function<void(int)>& body, bool together) {
    if (together) {
      threads_->run(body);
    } else {
      for (int k = 0; k < count_; ++k) body(k);
    }
  }

  int count_;
  bool steps_together_, resets_together_;
  std::unique_ptr<LockstepThreads> threads_;
};

// Algorithm 1's rounds as trainBamddpg reads them, and beneath them what makes them fast: the
// environments stepping side by side (EnvironmentTurns), each member's updates overlapping the
// steps (RoundUpdates, through the replay's announcement of the round's transitions), and the
// profile of where the time goes. A round draws the noise of every running environment (in
// environment order) and announces the round's transitions; then each environment acts and
// steps, each member's update starting as soon as the member has acted and its minibatch allows;
// the transitions are stored in environment order and the remaining updates submitted. The
// replay, the minibatches and the updates are those of acting, stepping, storing and updating one
// after another: an environment's action reads neither the replay nor the other environments, and
// an update that goes ahead draws no transition of its round. Only a round with a refused
// transition (NaN) differs: the updates that went ahead drew from the subsamples as if it had been
// stored (from stored transitions all the same).
class TrainingRounds {
 public:
  TrainingRounds(Ensemble& ensemble, CentralReplay& replay, const std::vector<Environment*>& environments,
                 const TrainConfig& config, TrainingProfile* profile)
      : ensemble_(ensemble),
        replay_(replay),
        config_(config),
        rollouts_(makeRollouts(ensemble, environments, config.n_step)),
        results_(rollouts_.size()),
        acts_(static_cast<size_t>(ensemble.size())),
        turns_(rollouts_),
        updates_(ensemble, replay, config.updates_per_step),
        withdraw_on_error_(replay),
        time_(profile ? *profile : unused_),
        noise_seed_(deriveSeed(config.seed, 1000)) {}

  // Every environment's episode: its member, s_1 and a fresh OU process.
  void beginEpisode(int episode, double noise_scale) {
    exploration_ = std::make_unique<Exploration>(config_, ensemble_.actionSize(), noise_scale, noise_seed_, episode,
                                                 rollouts_.size());
    timer_ = PartTimer();
    const int n_env = static_cast<int>(rollouts_.size());
    turns_.resets([&](int k) {
      startEpisode(rollouts_[static_cast<size_t>(k)], episode, ensemble_.size(), n_env, noise_scale, config_.seed);
    });
    timer_.lap(time_.race_starts_s);
  }

  bool running() const { return countRunning(rollouts_) > 0; }

  // N_t of every running environment, in environment order; the round's transitions announced.
  void drawNoise() {
    std::fill(acts_.begin(), acts_.end(), false);
    for (Rollout& r : rollouts_) {
      if (!r.running) continue;
      exploration_->draw(r);
      acts_[static_cast<size_t>(r.record.member)] = true;
    }
    timer_.lap(time_.acting_s);
    replay_.announce(countCompleting(rollouts_));
    timer_.lap(time_.storing_s);
  }

  // The members that do not act in this round may start their updates now.
  void updateIdleMembers() {
    updates_.begin(replay_.announcedSize() >= config_.warmup_transitions);
    for (int i = 0; i < ensemble_.size(); ++i) {
      if (!acts_[static_cast<size_t>(i)]) updates_.ahead(i);
    }
    timer_.lap(time_.staging_s);
  }

  // Each environment acts as soon as its member's updates are done, submits the member's next
  // update and steps. The profile is the loop thread's view: the waits, actions and updates
  // submitted of the environments it runs itself; the rest of the phase is waiting for the others.
  void actAndStep() {
    double waited = 0.0, acted = 0.0, staged = 0.0, phase = 0.0;
    turns_.steps([&](int k) {
      Rollout& r = rollouts_[static_cast<size_t>(k)];
      if (!r.running) return;
      const bool mine = turns_.stepsOnLoopThread(k);
      double unused_s = 0.0;
      PartTimer own;
      ensemble_.waitForMember(r.record.member);
      own.lap(mine ? waited : unused_s);
      exploration_->act(ensemble_, r);
      own.lap(mine ? acted : unused_s);
      updates_.ahead(r.record.member);
      own.lap(mine ? staged : unused_s);
      results_[static_cast<size_t>(k)] = r.env->step(r.action.data(), r.next_state.data());
    });
    timer_.lap(phase);
    time_.update_wait_s += waited;
    time_.acting_s += acted;
    time_.staging_s += staged;
    time_.environment_steps_s += phase - waited - acted - staged;
  }

  // The round's transitions that are whole (with one-step returns, every step's), all at once
  // as announced, or one by one when a step with a NaN or inf is cut (cutBefore); then s_t <- s_t+1.
  void store() {
    arrived_.clear();
    for (Rollout& r : rollouts_) {
      if (!r.running) continue;
      StepResult& result = results_[static_cast<size_t>(r.index)];
      if (!finiteStep(r, result)) {
        result = cutBefore(r);
        continue;
      }
      r.window.add(r.state.data(), r.action.data(), result.reward);
      if (r.window.full()) arrived_.push_back(r.window.takeOldest(r.next_state.data(), result.terminal));
    }
    if (!replay_.storeAnnounced(arrived_)) {
      for (const TransitionView& t : arrived_) replay_.store(t);
    }
    ended_.clear();
    for (Rollout& r : rollouts_) {
      if (!r.running) continue;
      ++time_.steps;
      if (advance(r, results_[static_cast<size_t>(r.index)], ++total_steps_, start_)) ended_.push_back(&r);
    }
    timer_.lap(time_.storing_s);
  }

  // The round's remaining updates, in the sequential order (the next member to act first).
  void updateMembers() {
    if (replay_.size() < config_.warmup_transitions) updates_.begin(false);
    updates_.rest(rollouts_.front().record.member, time_);
    timer_.lap(time_.staging_s);
  }

  // The ended episodes' last steps, whose returns the end cut short of n_step rewards: stored
  // after the round's updates, in environment order, so that none of those updates could have
  // drawn them (no announcement knows of an episode's end before its step).
  void storeEpisodeEnds() {
    for (Rollout* r : ended_) {
      const bool terminal = results_[static_cast<size_t>(r->index)].terminal;
      while (r->window.pending() > 0) replay_.store(r->window.takeOldest(r->state.data(), terminal));
    }
    timer_.lap(time_.storing_s);
  }

  // After the round's updates: a checkpoint the callback saves after episode k then holds what a
  // run of k episodes ends with.
  void reportEndedEpisodes(const EpisodeCallback& on_episode) {
    for (const Rollout* r : ended_) {
      if (on_episode) on_episode(r->record);
    }
    timer_.lap(time_.episode_ends_s);
  }

 private:
  Ensemble& ensemble_;
  CentralReplay& replay_;
  const TrainConfig& config_;
  std::vector<Rollout> rollouts_;
  std::vector<StepResult> results_;
  std::vector<TransitionView> arrived_;
  std::vector<Rollout*> ended_;
  std::vector<bool> acts_;  // per member: acts in this round
  EnvironmentTurns turns_;
  RoundUpdates updates_;
  AnnouncementGuard withdraw_on_error_;
  std::unique_ptr<Exploration> exploration_;
  TrainingProfile unused_;
  TrainingProfile& time_;
  PartTimer timer_;
  uint64_t noise_seed_;
  long total_steps_ = 0;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

// Algorithm 1. #Env == 1: the members take turns, one episode each; #Env > 1: member k is bound
// to environment k.
void trainBamddpg(Ensemble& ensemble, CentralReplay& replay, const std::vector<Environment*>& environments,
                  const TrainConfig& config, const EpisodeCallback& on_episode, TrainingProfile* profile,
                  const std::function<void()>& between_rounds) {
  checkArguments(ensemble, environments, config);
  TrainingRounds rounds(ensemble, replay, environments, config, profile);
  double noise_scale = std::max(std::pow(config.noise_decay, config.first_episode), config.min_noise_scale);
  for (int episode = config.first_episode; episode < config.first_episode + config.episodes; ++episode) {
    // Receive the initial state s_1 and a fresh random process N; member i acts in environment k.
    rounds.beginEpisode(episode, noise_scale);
    while (rounds.running()) {     // for t = 1 .. T
      rounds.drawNoise();          //   N_t
      rounds.updateIdleMembers();  //   (the members not acting now need no transition of this step)
      rounds.actAndStep();         //   a_t = mu_i(s_t | theta_i) + N_t; execute a_t, observe r_t and s_t+1
      rounds.store();              //   store (s_t, a_t, r_t, s_t+1) in R
      rounds.updateMembers();      //   every member: a minibatch of its own subsample; eq. 4-6; soft targets
      rounds.storeEpisodeEnds();   //   (n-step returns: an ended episode's last, shorter ones)
      rounds.reportEndedEpisodes(on_episode);
      if (between_rounds) between_rounds();
    }
    noise_scale = std::max(noise_scale * config.noise_decay, config.min_noise_scale);
  }
}

}  // namespace bamddpg
