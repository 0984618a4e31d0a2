#include "yaml_settings.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <sstream>

namespace bamddpg {
namespace tools {

namespace fs = std::filesystem;

std::string configDirectory() {
  // An installed tool is lib/bamddpg/NAME; its files are in share/bamddpg/config.
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    const fs::path installed = exe.parent_path().parent_path().parent_path() / "share/bamddpg/config";
    if (fs::exists(installed / "train_torcs.yaml")) return installed.string();
  }
  return BAMDDPG_SOURCE_CONFIG_DIR;
}

bool loadRunSettings(const std::string& resume, TextSettings& settings) {
  const std::string saved = resume + "/settings.yaml";
  if (resume.empty() || !fs::exists(saved)) return false;
  loadYamlFile(saved, settings);
  return true;
}

void loadYamlFile(const std::string& path, TextSettings& settings) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw SettingsError("settings file " + path + " cannot be read");
  } catch (const YAML::Exception& e) {
    throw SettingsError("settings file " + path + ": " + e.what());
  }
  if (root.IsNull()) return;  // an empty file
  if (!root.IsMap()) throw SettingsError("settings file " + path + " is not a map of key: value lines");
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    const YAML::Node& value = entry.second;
    if (value.IsScalar()) {
      settings.set(key, value.Scalar(), path);
    } else if (value.IsSequence()) {
      std::string list = "[";
      for (size_t i = 0; i < value.size(); ++i) {
        if (!value[i].IsScalar()) throw SettingsError("settings file " + path + ": " + key + " is a list of lists");
        list += (i ? ", " : "") + value[i].Scalar();
      }
      settings.set(key, list + "]", path);
    } else {
      throw SettingsError("settings file " + path + ": " + key + " is neither a value nor a [list]");
    }
  }
}

void applySettingFlags(Flags& flags, TextSettings& settings, const std::vector<FlagAlias>& aliases) {
  for (const std::string& name : flags.given()) {
    if (flags.isSwitch(name)) continue;
    const std::string origin = "--" + name;
    bool alias = false;
    for (const FlagAlias& a : aliases) {
      if (a.flag != name) continue;
      alias = true;
      const std::string value = flags.text(name, "");
      if (!a.split) {
        for (const std::string& key : a.keys) settings.set(key, value, origin);
        continue;
      }
      std::vector<std::string> items;
      std::istringstream in(value);
      for (std::string item; std::getline(in, item, ',');) items.push_back(item);
      if (items.size() != a.keys.size()) {
        throw SettingsError(origin + " wants " + std::to_string(a.keys.size()) + " comma-separated values");
      }
      for (size_t k = 0; k < items.size(); ++k) settings.set(a.keys[k], items[k], origin);
    }
    std::string key = name;
    for (char& ch : key) ch = ch == '-' ? '_' : ch;
    if (!alias && settings.has(key)) settings.set(key, flags.text(name, ""), origin);
  }
}

void rejectUnreadSettings(const TextSettings& settings) {
  const std::vector<std::string> unread = settings.unread();
  if (unread.empty()) return;
  std::string names;
  for (const std::string& key : unread) names += (names.empty() ? "" : ", ") + settings.describe(key);
  throw SettingsError("unknown " + names);
}

}  // namespace tools
}  // namespace bamddpg
