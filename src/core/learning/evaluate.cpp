#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "bamddpg/learning/train.h"

namespace bamddpg {

PolicyScore evaluatePolicy(Ensemble& ensemble, Environment& environment, int policy, int episodes, uint64_t seed) {
  if (episodes < 1) throw std::invalid_argument("evaluate: episodes must be >= 1");
  if (policy < 0 || policy > ensemble.size())
    throw std::invalid_argument("evaluate: no policy " + std::to_string(policy));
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
