// The borders of a TORCS track's main surface, as our robot module reads them from the track
// TORCS loaded (so any track works, with nothing shipped per track), for drawing the track in rviz.
// Points are in TORCS's global frame, which the bridge's odom frame is (REP 103: metres, x and y
// in the plane), one pair per sample along the track's middle, in driving order; the loop closes.
#pragma once

#include <string>
#include <vector>

namespace bamddpg {

struct BorderPoint {
  double left_x = 0.0, left_y = 0.0;    // the left edge, seen in the driving direction
  double right_x = 0.0, right_y = 0.0;  // the right edge
};

// The file the robot module writes: a comment line, then one "left_x left_y right_x right_y" line
// per point, in the C locale.
std::string trackBordersText(const std::vector<BorderPoint>& points);

// Writes the file whole or not at all (a temporary file renamed over `path`), so that a reader
// never sees half a track. Throws std::runtime_error naming the path when it cannot.
void writeTrackBorders(const std::string& path, const std::vector<BorderPoint>& points);

// Reads such a file. Throws std::runtime_error naming the path and line for a missing file, a
// malformed or non-finite line, or fewer than three points (no loop to draw).
std::vector<BorderPoint> readTrackBorders(const std::string& path);

}  // namespace bamddpg
