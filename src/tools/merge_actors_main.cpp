// bamddpg_merge_actors: one actors checkpoint holding the members of several (of one shape), so
// that the mean of all their actions drives: a run's last lap checks as one ensemble, say. With
// --policy, the TORCS policy settings of a file (over config/torcs_policy.yaml) go into OUT: how a
// checkpoint written before actors files stored their policy is given it.
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/run/run_settings.h"
#include "yaml_settings.h"

namespace {

constexpr const char* kUsage =
    "usage: bamddpg_merge_actors [--policy SETTINGS.yaml [--replace]] OUT.ckpt IN.ckpt...\n"
    "  OUT holds every member of the INs, in their order (actors only), and the policy they store;\n"
    "  the INs must share their actors' shape and store the same policy, or none. Without\n"
    "  --policy, at least two INs. --policy: OUT stores the TORCS policy (action repeat, pedals,\n"
    "  gearbox, observation) of SETTINGS.yaml over config/torcs_policy.yaml; an IN storing another\n"
    "  is refused, unless --replace: then OUT stores it in place of the INs' (printing each setting\n"
    "  it changes), the same networks driven another way (another gearbox, say).\n";

bamddpg::SettingsList policyOf(const std::string& file) {
  const auto settings = std::make_shared<bamddpg::TextSettings>();
  bamddpg::tools::loadYamlFile(bamddpg::tools::configDirectory() + "/torcs_policy.yaml", *settings);
  bamddpg::tools::loadYamlFile(file, *settings);
  return bamddpg::torcsPolicySettings(bamddpg::readTorcsPolicy(bamddpg::SettingsReader(settings)));
}

// What --replace changes in the first input's stored policy.
void printReplaced(const std::string& input, const bamddpg::SettingsList& policy) {
  const bamddpg::SettingsList stored = bamddpg::inspectCheckpoint(input).policy;
  for (const bamddpg::SettingChange& change : bamddpg::settingChanges(policy, stored)) {
    std::printf("bamddpg_merge_actors: %s: %s (stored: %s)\n", change.key.c_str(), change.value.c_str(),
                change.other.value_or("none").c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  std::string policy_file;
  bool replace = false;
  if (args.size() >= 2 && args[0] == "--policy") {
    policy_file = args[1];
    args.erase(args.begin(), args.begin() + 2);
    replace = !args.empty() && args[0] == "--replace";
    if (replace) args.erase(args.begin());
  }
  if (args.size() < (policy_file.empty() ? 3u : 2u)) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  try {
    const std::vector<std::string> inputs(args.begin() + 1, args.end());
    const bamddpg::SettingsList policy = policy_file.empty() ? bamddpg::SettingsList{} : policyOf(policy_file);
    if (replace) printReplaced(inputs.front(), policy);
    const int members = bamddpg::mergeActors(inputs, args[0], policy, replace);
    std::printf("bamddpg_merge_actors: %s holds %d members of %zu checkpoint(s)%s\n", args[0].c_str(), members,
                inputs.size(), policy.empty() ? "" : (", and the policy of " + policy_file).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bamddpg_merge_actors: %s\n", e.what());
    return 1;
  }
}
