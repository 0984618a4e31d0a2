#include "bamddpg/util/settings.h"

#include <charconv>
#include <cmath>

namespace bamddpg {

namespace {

std::string trimmed(const std::string& s) {
  const size_t first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

// The whole text as a number, or nothing: "12abc" is not 12.
template <typename T>
bool parseNumber(const std::string& text, T& out) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') ++begin;  // YAML allows it, from_chars does not
  const auto result = std::from_chars(begin, end, out);
  return result.ec == std::errc() && result.ptr == end && begin != end;
}

}  // namespace

std::vector<SettingChange> settingChanges(const SettingsList& list, const SettingsList& other) {
  const std::map<std::string, std::string> values(other.begin(), other.end());
  std::vector<SettingChange> changes;
  for (const auto& [key, value] : list) {
    const auto found = values.find(key);
    if (found == values.end()) {
      changes.push_back({key, value, std::nullopt});
    } else if (found->second != value) {
      changes.push_back({key, value, found->second});
    }
  }
  return changes;
}

std::string settingText(double v) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
  return std::string(buffer, result.ptr);
}

std::string settingList(const std::vector<std::string>& items) {
  std::string out = "[";
  for (size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  return out + "]";
}

std::string settingList(const std::vector<double>& values) {
  std::vector<std::string> items;
  for (double value : values) items.push_back(settingText(value));
  return settingList(items);
}

std::vector<std::string> settingItems(const std::string& text) {
  std::string inner = text;
  if (inner.size() >= 2 && inner.front() == '[' && inner.back() == ']') inner = inner.substr(1, inner.size() - 2);
  std::vector<std::string> out;
  if (trimmed(inner).empty()) return out;
  size_t start = 0;
  while (true) {
    const size_t comma = inner.find(',', start);
    out.push_back(trimmed(inner.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

int SettingsReader::positiveInt(const std::string& key) const {
  return get<int>(
      key, [](const int& v) { return v > 0; }, "a positive integer");
}

int SettingsReader::nonNegativeInt(const std::string& key) const {
  return get<int>(
      key, [](const int& v) { return v >= 0; }, "an integer >= 0");
}

double SettingsReader::positive(const std::string& key) const {
  return get<double>(
      key, [](const double& v) { return v > 0.0 && std::isfinite(v); }, "> 0");
}

double SettingsReader::nonNegative(const std::string& key) const {
  return get<double>(
      key, [](const double& v) { return v >= 0.0 && std::isfinite(v); }, ">= 0");
}

double SettingsReader::inRange(const std::string& key, double low, double high) const {
  return get<double>(
      key, [=](const double& v) { return v >= low && v <= high; },
      "in [" + settingText(low) + ", " + settingText(high) + "]");
}

std::vector<int> SettingsReader::layerSizes(const std::string& key) const {
  return get<std::vector<int>>(
      key,
      [](const std::vector<int>& v) {
        if (v.empty()) return false;
        for (int s : v) {
          if (s < 1) return false;
        }
        return true;
      },
      "a non-empty list of positive layer sizes");
}

std::string SettingsReader::oneOf(const std::string& key, const std::vector<std::string>& names) const {
  std::string rule;
  for (size_t i = 0; i < names.size(); ++i) rule += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return get<std::string>(
      key,
      [&](const std::string& v) {
        for (const std::string& name : names) {
          if (v == name) return true;
        }
        return false;
      },
      rule);
}

void TextSettings::set(const std::string& key, const std::string& text, const std::string& origin) {
  values_[key] = Value{trimmed(text), origin};
}

std::vector<std::string> TextSettings::unread() const {
  std::vector<std::string> keys;
  for (const auto& entry : values_) {
    if (!read_.count(entry.first)) keys.push_back(entry.first);
  }
  return keys;
}

const TextSettings::Value* TextSettings::find(const std::string& key) const {
  read_.insert(key);
  const auto it = values_.find(key);
  return it == values_.end() ? nullptr : &it->second;
}

SettingsError TextSettings::wrongType(const std::string& key, const Value& value, const char* wanted) const {
  return SettingsError(describe(key) + " is '" + value.text + "', not " + wanted);
}

std::vector<std::string> TextSettings::items(const std::string& key, const Value& value) const {
  const std::string& text = value.text;
  if (!text.empty() && text.front() == '[' && text.back() != ']') throw wrongType(key, value, "a [list]");
  return settingItems(text);
}

bool TextSettings::read(const std::string& key, bool& out) const {
  const Value* v = find(key);
  if (!v) return false;
  // YAML's words, and 1 / 0 as the tools' flags have always taken them.
  if (v->text == "true" || v->text == "True" || v->text == "1") {
    out = true;
  } else if (v->text == "false" || v->text == "False" || v->text == "0") {
    out = false;
  } else {
    throw wrongType(key, *v, "true or false");
  }
  return true;
}

bool TextSettings::read(const std::string& key, int& out) const {
  const Value* v = find(key);
  if (!v) return false;
  if (!parseNumber(v->text, out)) throw wrongType(key, *v, "an integer");
  return true;
}

bool TextSettings::read(const std::string& key, double& out) const {
  const Value* v = find(key);
  if (!v) return false;
  if (!parseNumber(v->text, out) || !std::isfinite(out)) throw wrongType(key, *v, "a finite number");
  return true;
}

bool TextSettings::read(const std::string& key, std::string& out) const {
  const Value* v = find(key);
  if (!v) return false;
  if (!v->text.empty() && v->text.front() == '[') throw wrongType(key, *v, "a single word");
  out = v->text;
  return true;
}

template <typename T>
bool TextSettings::readNumbers(const std::string& key, std::vector<T>& out, const char* wanted) const {
  const Value* v = find(key);
  if (!v) return false;
  out.clear();
  for (const std::string& item : items(key, *v)) {
    T number{};
    if (!parseNumber(item, number) || !std::isfinite(static_cast<double>(number))) throw wrongType(key, *v, wanted);
    out.push_back(number);
  }
  return true;
}

bool TextSettings::read(const std::string& key, std::vector<int>& out) const {
  return readNumbers(key, out, "a list of integers");
}

bool TextSettings::read(const std::string& key, std::vector<double>& out) const {
  return readNumbers(key, out, "a list of finite numbers");
}

bool TextSettings::read(const std::string& key, std::vector<std::string>& out) const {
  const Value* v = find(key);
  if (!v) return false;
  out = items(key, *v);
  return true;
}

std::string TextSettings::describe(const std::string& key) const {
  const auto it = values_.find(key);
  return "setting " + key + (it == values_.end() ? "" : " (from " + it->second.origin + ")");
}

}  // namespace bamddpg
