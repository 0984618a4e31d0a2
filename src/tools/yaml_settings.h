// The tools' settings: config/*.yaml (the files the nodes are started with) read into the core's
// TextSettings, then flags on top, one key each.
#pragma once

#include <string>
#include <vector>

#include "bamddpg/util/settings.h"
#include "flags.h"

namespace bamddpg {
namespace tools {

// The package's config directory: share/bamddpg/config beside an installed tool, else the
// source tree's.
std::string configDirectory();

// Adds every key of each flat YAML file (later files win); throws SettingsError for a file that
// is missing, malformed, or holds anything but key: scalar or key: [scalars].
void loadYamlFile(const std::string& path, TextSettings& settings);

// A resumed run's settings: the settings.yaml its directory `resume` holds, over `settings` (the
// shipped files, for the keys an older run's file lacks). Returns whether there was one.
bool loadRunSettings(const std::string& resume, TextSettings& settings);

// A tool's shorter name for one or more keys. With `split`, the flag's comma-separated items go
// one to each key in order; else every key gets the whole value.
struct FlagAlias {
  std::string flag;
  std::vector<std::string> keys;
  bool split = false;
};

// Applies the flags that name settings: --KEY-WITH-DASHES VALUE for any key `settings` holds
// (--replay-capacity 1000000), and the aliases. Flags the tool reads itself are left alone.
void applySettingFlags(Flags& flags, TextSettings& settings, const std::vector<FlagAlias>& aliases);

// Throws SettingsError naming every key no reader asked for (a typo in a file or a flag).
void rejectUnreadSettings(const TextSettings& settings);

}  // namespace tools
}  // namespace bamddpg
