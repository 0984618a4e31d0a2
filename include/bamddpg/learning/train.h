// Algorithm 1 (BAMDDPG) over one or several environments.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "bamddpg/envs/environment.h"
#include "bamddpg/learning/central_replay.h"
#include "bamddpg/learning/ensemble.h"
#include "bamddpg/learning/ou_noise.h"
#include "bamddpg/learning/training_profile.h"

namespace bamddpg {

struct TrainConfig {
  int episodes = 600;
  // Number of the first episode: a run continued in chunks numbers its episodes, takes turns and
  // decays the noise as if it had run in one go.
  int first_episode = 0;
  // Transitions stored before the first update (the buffer must hold a few minibatches first).
  Index warmup_transitions = 1000;
  // Updates of every member per environment step (Algorithm 1: 1).
  int updates_per_step = 1;
  // Rewards in a stored transition (n-step returns, ReturnWindow): the critic's target sums n
  // rewards and bootstraps from the state n steps on with gamma^n (Algorithm 1: 1, one step).
  int n_step = 1;
  // OU process per action dimension; one value is repeated for every dimension.
  std::vector<OuParams> noise{OuParams{}};
  // The noise scale sigma is multiplied by this after every episode (1 keeps it constant),
  // down to min_noise_scale of its initial value.
  double noise_decay = 1.0;
  double min_noise_scale = 0.0;
  // Exploration only: in each step, action dimension `gated_dimension` takes the actor's noisy
  // value with probability gate_keep_probability and gate_released_value otherwise (-1: off).
  // For TORCS's brake: a member whose actor learnt to brake still drives in most steps, so the
  // replay keeps showing what moving pays (a car that brakes as it pleases parks and learns nothing).
  int gated_dimension = -1;
  double gate_keep_probability = 1.0;
  double gate_released_value = -1.0;
  // Exploration only: in a step outside a pulse, a pulse begins with probability
  // pulse_probability times the episode's noise scale; for pulse_steps steps (this one included)
  // dimension `gated_dimension` is held at pulse_value. For TORCS's brake at full (1): the OU
  // noise around a brake near 0 never tries one, so the critic never sees what full braking before
  // a turn is worth. A gate that releases the brake overrides a pulse.
  double pulse_probability = 0.0;
  int pulse_steps = 5;
  double pulse_value = 1.0;
  uint64_t seed = 1;
  // Throws std::invalid_argument naming the field.
  void validate() const;
};

struct EpisodeRecord {
  int episode = 0;
  int environment = 0;
  int member = 0;  // the acting subpolicy
  int steps = 0;
  double total_reward = 0.0;
  bool success = false;
  long total_steps = 0;       // environment steps so far, over all environments
  double noise_scale = 1.0;   // the episode's sigma as a share of the configured one
  double wall_seconds = 0.0;  // since training started
};

using EpisodeCallback = std::function<void(const EpisodeRecord&)>;

// The member acting in environment k during an episode: with one environment the members take
// turns episode by episode; with several, member k is bound to environment k.
int actingMember(int episode, int environment, int members, int environments);

// Runs Algorithm 1. With several environments there must be one per member. `on_episode` is
// called after every finished episode of every environment, once the updates of its last step
// have been submitted: the ensemble it sees after episode k is the one a run of k episodes ends
// with (waiting for a member, as reading it does, finishes them). The ensemble and the replay keep
// their state, so a run can continue where another stopped. Environments that wait on a simulator
// reset and step side by side, on a thread each; the results are the same as one after the other.
// `profile`, when given, has this call's time per part added to it. `between_rounds`, when given,
// is called on this thread after every round of steps, when no environment steps and no update is
// submitted until it returns: what it reads of a member (waiting for it) is whole (a save service).
void trainBamddpg(Ensemble& ensemble, CentralReplay& replay, const std::vector<Environment*>& environments,
                  const TrainConfig& config, const EpisodeCallback& on_episode = {}, TrainingProfile* profile = nullptr,
                  const std::function<void()>& between_rounds = {});

// Score of one policy over the evaluation episodes.
struct PolicyScore {
  std::string name;  // "subpolicy 1".."subpolicy N", "aggregated"
  int episodes = 0;
  double total_reward = 0.0;
  double average_reward = 0.0;
  int successes = 0;
  double average_steps = 0.0;
};

// Runs every subpolicy and then the aggregate, without noise, on the same `episodes` episodes
// (episode k of every policy starts from the same reset seed).
std::vector<PolicyScore> evaluatePolicies(Ensemble& ensemble, Environment& environment, int episodes, uint64_t seed);

// The same for one policy: member `policy` (0..N-1), or the aggregate when policy == N.
PolicyScore evaluatePolicy(Ensemble& ensemble, Environment& environment, int policy, int episodes, uint64_t seed);

// The Table 1 comparison as a Markdown table and as JSON.
std::string scoresMarkdown(const std::vector<PolicyScore>& scores);
std::string scoresJson(const std::vector<PolicyScore>& scores);

}  // namespace bamddpg
