// The borders of the track TORCS loaded, sampled for drawing (inside TORCS).
#pragma once

#include <track.h>

#include <vector>

#include "bamddpg/envs/torcs/track_borders.h"

namespace bamddpg {
namespace torcs_robot {

// The main surface's left and right edges every `spacing_m` metres or closer (each segment split
// evenly, its start included), from the start line round the loop.
std::vector<BorderPoint> sampleTrackBorders(const tTrack* track, double spacing_m);

}  // namespace torcs_robot
}  // namespace bamddpg
