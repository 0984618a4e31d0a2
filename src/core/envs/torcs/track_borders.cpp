#include "bamddpg/envs/torcs/track_borders.h"

#include <unistd.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "bamddpg/util/text_file.h"

namespace bamddpg {

namespace {

constexpr char kHeader[] = "# bamddpg track borders: left_x left_y right_x right_y (m, TORCS's global frame)";

// Shortest round-trip form, whatever the process's locale (TORCS sets its own).
void appendNumber(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

}  // namespace

std::string trackBordersText(const std::vector<BorderPoint>& points) {
  std::string text = std::string(kHeader) + "\n";
  for (const BorderPoint& p : points) {
    for (double v : {p.left_x, p.left_y, p.right_x, p.right_y}) {
      appendNumber(text, v);
      text += ' ';
    }
    text.back() = '\n';
  }
  return text;
}

void writeTrackBorders(const std::string& path, const std::vector<BorderPoint>& points) {
  const std::string partial = path + ".partial." + std::to_string(::getpid());
  writeTextFile(partial, trackBordersText(points));
  if (std::rename(partial.c_str(), path.c_str()) != 0) {
    std::remove(partial.c_str());
    throw std::runtime_error("cannot move the track borders to " + path);
  }
}

std::vector<BorderPoint> readTrackBorders(const std::string& path) {
  std::istringstream in(readTextFile(path));
  std::vector<BorderPoint> points;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    std::array<double, 4> v{};
    const char* at = line.data();
    const char* const end = line.data() + line.size();
    for (size_t k = 0; k < v.size(); ++k) {
      while (at < end && *at == ' ') ++at;
      const auto result = std::from_chars(at, end, v[k]);
      if (result.ec != std::errc() || !std::isfinite(v[k])) {
        throw std::runtime_error(path + ":" + std::to_string(number) + ": not four finite numbers");
      }
      at = result.ptr;
    }
    if (at != end) throw std::runtime_error(path + ":" + std::to_string(number) + ": more than four numbers");
    points.push_back({v[0], v[1], v[2], v[3]});
  }
  if (points.size() < 3) throw std::runtime_error(path + ": fewer than three points, no track to draw");
  return points;
}

}  // namespace bamddpg
