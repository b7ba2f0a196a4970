#pragma once
// Private state of RobotModel, shared by the model's .cpp files only.

#include <kdl/chain.hpp>

#include <cstddef>
#include <utility>
#include <vector>

#include "ident/model/robot_model.hpp"

namespace ident {

struct RobotModel::Impl {
  std::string robot_yaml;
  std::string urdf;
  std::string base_link;
  std::string tip_link;
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};
  std::vector<JointDrive> drives;
  // 1-based line and column of joints[j] in robot.yaml, for messages that name it.
  std::vector<std::pair<std::size_t, std::size_t>> joint_places;
  std::vector<BodyInfo> bodies;
  Eigen::Isometry3d tip_offset = Eigen::Isometry3d::Identity();
  std::vector<std::string> notes;
  KDL::Chain
      chain;  // one segment per movable joint, inertia of the folded body, armature on the joint
  double reach = 0.0;
};

}  // namespace ident
