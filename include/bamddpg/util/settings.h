// Settings by key, as config/*.yaml names them. The nodes read them from ROS parameters, the
// tools from the same YAML files with flags on top; both go through one SettingsReader and the
// readers of run_settings.h, so a key's name, its checks and its meaning live in one place.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace bamddpg {

// A setting that is missing, of the wrong type or out of its range; the message names it.
class SettingsError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Key-value lines in order; a value is YAML text (a number, a word, a [list]).
using SettingsList = std::vector<std::pair<std::string, std::string>>;

// A key two settings lists disagree on: `other` is the second list's value, none when it lacks the key.
struct SettingChange {
  std::string key;
  std::string value;
  std::optional<std::string> other;
};
// The keys of `list` that `other` holds with another value or lacks, in `list`'s order: how a
// resumed run's, a checkpoint's and a merge's settings are told apart.
std::vector<SettingChange> settingChanges(const SettingsList& list, const SettingsList& other);

// A number as the shortest text that reads back to the same double, whatever the locale.
std::string settingText(double value);
// A list as settings files write it: [a, b, c].
std::string settingList(const std::vector<std::string>& items);
std::string settingList(const std::vector<double>& values);
// The items of "[a, b]" or "a, b" (a flag's or a launch argument's list), trimmed; none of "" or "[]".
std::vector<std::string> settingItems(const std::string& text);

// Where settings come from. read() sets `out` and returns true when `key` is present, returns
// false when it is absent, and throws SettingsError when it is present with another type.
class SettingsSource {
 public:
  virtual ~SettingsSource() = default;
  virtual bool read(const std::string& key, bool& out) const = 0;
  virtual bool read(const std::string& key, int& out) const = 0;
  virtual bool read(const std::string& key, double& out) const = 0;
  virtual bool read(const std::string& key, std::string& out) const = 0;
  virtual bool read(const std::string& key, std::vector<int>& out) const = 0;
  virtual bool read(const std::string& key, std::vector<double>& out) const = 0;
  virtual bool read(const std::string& key, std::vector<std::string>& out) const = 0;
  // How an error message names the key ("parameter /trainer/gamma", "setting gamma (from FILE)").
  virtual std::string describe(const std::string& key) const = 0;
};

// Typed access with checks: a missing key is an error, never a default hidden in code.
class SettingsReader {
 public:
  explicit SettingsReader(std::shared_ptr<const SettingsSource> source) : source_(std::move(source)) {}
  virtual ~SettingsReader() = default;

  // The value of `key`; throws SettingsError when it is missing, of another type, or fails
  // `valid` (whose `rule` then completes the message "must be ...").
  template <typename T>
  T get(const std::string& key, const std::function<bool(const T&)>& valid = {}, const std::string& rule = "") const {
    T value{};
    if (!source_->read(key, value)) throw SettingsError(source_->describe(key) + " is missing");
    if (valid && !valid(value)) throw SettingsError(source_->describe(key) + " must be " + rule);
    return value;
  }

  int positiveInt(const std::string& key) const;
  int nonNegativeInt(const std::string& key) const;
  double positive(const std::string& key) const;
  double nonNegative(const std::string& key) const;  // finite and >= 0
  double inRange(const std::string& key, double low, double high) const;
  std::vector<int> layerSizes(const std::string& key) const;
  // One of `names` (their list completes the message).
  std::string oneOf(const std::string& key, const std::vector<std::string>& names) const;

  const SettingsSource& source() const { return *source_; }

 private:
  std::shared_ptr<const SettingsSource> source_;
};

// Settings held as YAML text per key: a number, true/false, a word, a [flow, list]. The tools fill
// it from config/*.yaml and then from flags; each value remembers where it came from, and the
// keys no reader asked for can be listed (a typo in a file or a flag is an error, not ignored).
class TextSettings : public SettingsSource {
 public:
  void set(const std::string& key, const std::string& text, const std::string& origin);
  bool has(const std::string& key) const { return values_.count(key) > 0; }
  // Counts `key` as used without reading it (a key meant for another program).
  void ignore(const std::string& key) const { read_.insert(key); }
  std::vector<std::string> unread() const;

  bool read(const std::string& key, bool& out) const override;
  bool read(const std::string& key, int& out) const override;
  bool read(const std::string& key, double& out) const override;
  bool read(const std::string& key, std::string& out) const override;
  bool read(const std::string& key, std::vector<int>& out) const override;
  bool read(const std::string& key, std::vector<double>& out) const override;
  bool read(const std::string& key, std::vector<std::string>& out) const override;
  std::string describe(const std::string& key) const override;

 private:
  struct Value {
    std::string text;
    std::string origin;
  };
  const Value* find(const std::string& key) const;
  // The items of a [list] (a single value is a list of one).
  std::vector<std::string> items(const std::string& key, const Value& value) const;
  SettingsError wrongType(const std::string& key, const Value& value, const char* wanted) const;
  template <typename T>
  bool readNumbers(const std::string& key, std::vector<T>& out, const char* wanted) const;

  std::map<std::string, Value> values_;
  mutable std::set<std::string> read_;
};

}  // namespace bamddpg
