// The planar 2-link arm's geometry, read from its URDF with urdfdom.
#pragma once

#include <stdexcept>
#include <string>

namespace bamddpg {

class ArmModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ArmJoint {
  std::string name;
  bool continuous = true;  // angle wraps to [0, 2 pi); otherwise it is held inside [lower, upper]
  double lower = 0.0;
  double upper = 0.0;
};

struct ArmGeometry {
  double link1_length = 0.0;  // metres: shoulder to elbow
  double link2_length = 0.0;  // metres: elbow to finger
  ArmJoint shoulder;
  ArmJoint elbow;
  std::string base_frame, link1_frame, link2_frame, finger_frame;
};

// Expects the chain root -(revolute or continuous about z)-> link1 -(revolute or continuous about
// z, offset along the link)-> link2 -(fixed, offset)-> finger, the arm in the x-y plane.
// Throws ArmModelError naming what is missing or malformed.
ArmGeometry armGeometryFromUrdf(const std::string& urdf_xml);
ArmGeometry armGeometryFromUrdfFile(const std::string& path);

}  // namespace bamddpg
