#include "track_sampling.h"

#include <robottools.h>

#include <algorithm>
#include <cmath>

namespace bamddpg {
namespace torcs_robot {

std::vector<BorderPoint> sampleTrackBorders(const tTrack* track, double spacing_m) {
  std::vector<BorderPoint> points;
  if (track == nullptr || track->seg == nullptr) return points;
  // track->seg is the last segment of the loop; its next one starts at the start line.
  tTrackSeg* const first = track->seg->next;
  tTrackSeg* seg = first;
  for (int s = 0; s < track->nseg && seg != nullptr; ++s, seg = seg->next) {
    const int pieces = std::max(1, static_cast<int>(std::ceil(seg->length / spacing_m)));
    for (int k = 0; k < pieces; ++k) {
      const double share = static_cast<double>(k) / pieces;
      tTrkLocPos at{};
      at.seg = seg;
      at.type = TR_LPOS_MAIN;
      // Along a straight in metres, along a turn in radians.
      at.toStart = static_cast<tdble>(share * (seg->type == TR_STR ? seg->length : seg->arc));
      BorderPoint p;
      tdble x = 0, y = 0;
      at.toRight = static_cast<tdble>(seg->startWidth + share * (seg->endWidth - seg->startWidth));
      RtTrackLocal2Global(&at, &x, &y, TR_TORIGHT);
      p.left_x = x;
      p.left_y = y;
      at.toRight = 0;
      RtTrackLocal2Global(&at, &x, &y, TR_TORIGHT);
      p.right_x = x;
      p.right_y = y;
      points.push_back(p);
    }
    if (seg->next == first) break;
  }
  return points;
}

}  // namespace torcs_robot
}  // namespace bamddpg
