#include "bamddpg/envs/arm/arm_geometry.h"

#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace bamddpg {

namespace {

[[noreturn]] void fail(const std::string& what) { throw ArmModelError("arm URDF: " + what); }

urdf::JointConstSharedPtr onlyChildJoint(const urdf::LinkConstSharedPtr& link) {
  if (link->child_joints.size() != 1) {
    fail("link '" + link->name + "' must have exactly one child joint, it has " +
         std::to_string(link->child_joints.size()));
  }
  return link->child_joints.front();
}

ArmJoint rotaryJoint(const urdf::JointConstSharedPtr& joint) {
  if (joint->type != urdf::Joint::REVOLUTE && joint->type != urdf::Joint::CONTINUOUS) {
    fail("joint '" + joint->name + "' must be revolute or continuous");
  }
  const urdf::Vector3& axis = joint->axis;
  if (std::abs(axis.x) > 1e-9 || std::abs(axis.y) > 1e-9 || axis.z < 0.5) {
    fail("joint '" + joint->name + "' must turn about +z (the arm is planar)");
  }
  ArmJoint out;
  out.name = joint->name;
  out.continuous = joint->type == urdf::Joint::CONTINUOUS;
  if (!out.continuous) {
    if (!joint->limits) fail("revolute joint '" + joint->name + "' has no <limit>");
    out.lower = joint->limits->lower;
    out.upper = joint->limits->upper;
    if (!(out.lower < out.upper)) fail("joint '" + joint->name + "' has lower >= upper");
  }
  return out;
}

double planarOffset(const urdf::JointConstSharedPtr& joint) {
  const urdf::Vector3& p = joint->parent_to_joint_origin_transform.position;
  if (std::abs(p.z) > 1e-9) fail("joint '" + joint->name + "' leaves the x-y plane");
  const double length = std::hypot(p.x, p.y);
  if (!(length > 0.0)) fail("joint '" + joint->name + "' must sit at a distance from its parent (a link length)");
  return length;
}

}  // namespace

ArmGeometry armGeometryFromUrdf(const std::string& urdf_xml) {
  if (urdf_xml.empty()) fail("the description is empty");
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_xml);
  if (!model) fail("urdfdom could not parse the description (malformed XML or URDF)");
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) fail("no root link");

  ArmGeometry g;
  g.base_frame = root->name;
  const urdf::JointConstSharedPtr shoulder = onlyChildJoint(root);
  g.shoulder = rotaryJoint(shoulder);
  const urdf::LinkConstSharedPtr link1 = model->getLink(shoulder->child_link_name);
  g.link1_frame = link1->name;

  const urdf::JointConstSharedPtr elbow = onlyChildJoint(link1);
  g.elbow = rotaryJoint(elbow);
  g.link1_length = planarOffset(elbow);
  const urdf::LinkConstSharedPtr link2 = model->getLink(elbow->child_link_name);
  g.link2_frame = link2->name;

  const urdf::JointConstSharedPtr finger = onlyChildJoint(link2);
  if (finger->type != urdf::Joint::FIXED) fail("joint '" + finger->name + "' to the finger must be fixed");
  g.link2_length = planarOffset(finger);
  g.finger_frame = finger->child_link_name;
  return g;
}

ArmGeometry armGeometryFromUrdfFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail("cannot open '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  return armGeometryFromUrdf(text.str());
}

}  // namespace bamddpg
