// The settings a tool writes into its run directory carry config/train_*.yaml's keys and, for the
// defaults, its values: a run's settings.yaml reads like the YAML a node is started with.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <sstream>

#include "bamddpg/run_settings.h"
#include "bamddpg/text_file.h"

using namespace bamddpg;

namespace {

// "key: value  # comment" lines of a flat YAML file.
std::map<std::string, std::string> readFlatYaml(const std::string& path) {
  std::map<std::string, std::string> values;
  std::istringstream in(readTextFile(path));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line[0] == ' ') continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string value = line.substr(colon + 1);
    value = value.substr(0, value.find('#'));
    value.erase(0, value.find_first_not_of(' '));
    value.erase(value.find_last_not_of(' ') + 1);
    values[line.substr(0, colon)] = value;
  }
  return values;
}

// Equal as numbers where both are numbers, element by element in lists, else as text.
bool sameValue(std::string a, std::string b) {
  auto strip = [](std::string& s) {
    if (!s.empty() && s.front() == '[') s = s.substr(1, s.size() - 2);
  };
  strip(a);
  strip(b);
  std::istringstream x(a), y(b);
  std::string u, v;
  while (true) {
    const bool more_x = static_cast<bool>(std::getline(x, u, ',')), more_y = static_cast<bool>(std::getline(y, v, ','));
    if (more_x != more_y) return false;
    if (!more_x) return true;
    char* end_u = nullptr;
    char* end_v = nullptr;
    const double du = std::strtod(u.c_str(), &end_u), dv = std::strtod(v.c_str(), &end_v);
    const bool numbers = *end_u == '\0' && *end_v == '\0' && !u.empty() && !v.empty();
    auto trim = [](std::string s) {
      s.erase(0, s.find_first_not_of(' '));
      s.erase(s.find_last_not_of(' ') + 1);
      return s;
    };
    if (numbers ? du != dv : trim(u) != trim(v)) return false;
  }
}

void expectMatchesYaml(const SettingsList& settings, const std::vector<std::string>& files) {
  std::map<std::string, std::string> yaml;
  for (const std::string& f : files) {
    const auto values = readFlatYaml(f);
    yaml.insert(values.begin(), values.end());
  }
  int compared = 0;
  for (const auto& [key, value] : settings) {
    const auto found = yaml.find(key);
    if (found == yaml.end()) {
      ADD_FAILURE() << "setting '" << key << "' is no key of the YAML";
      continue;
    }
    EXPECT_TRUE(sameValue(value, found->second)) << key << ": written " << value << ", YAML " << found->second;
    ++compared;
  }
  EXPECT_GE(compared, 25);
}

}  // namespace

TEST(RunSettings, TheTorcsDefaultsWriteTheShippedYaml) {
  SettingsList s = torcsSettings(defaultTorcsExperiment());
  // The training track is the launch file's argument, not a YAML key.
  s.erase(std::remove_if(s.begin(), s.end(), [](const auto& kv) { return kv.first == "track"; }), s.end());
  expectMatchesYaml(s, {BAMDDPG_CONFIG_DIR "/train_torcs.yaml", BAMDDPG_CONFIG_DIR "/torcs_policy.yaml"});
}

TEST(RunSettings, TheArmDefaultsWriteTheShippedYaml) {
  expectMatchesYaml(armSettings(defaultArmExperiment()), {BAMDDPG_CONFIG_DIR "/train_arm.yaml"});
}

TEST(RunSettings, NumbersReadBackExactly) {
  TorcsExperimentConfig c = defaultTorcsExperiment();
  c.ensemble.member.tau = 0.1 + 0.2;  // 0.30000000000000004
  const std::string yaml = settingsYaml(torcsSettings(c), "a test");
  EXPECT_NE(yaml.find("tau: 0.30000000000000004\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("actor_hidden: [128, 128]\n"), std::string::npos) << yaml;
  EXPECT_EQ(yaml.rfind("# ", 0), 0u);
}
