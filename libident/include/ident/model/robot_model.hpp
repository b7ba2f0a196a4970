#pragma once
// The robot: robot.yaml (docs/formats.md) + its URDF, reduced to the serial chain
// base_link -> tip_link with fixed joints folded into their neighbouring links.
//
// RobotModel is immutable after loading and cheap to copy (shared, read-only state).
// All per-sample computations live in ident/model/dynamics.hpp and write into a
// DynamicsWorkspace built from the model.
//
// Frames: everything is expressed in the base_link frame unless a name says otherwise.
// Body j (1..n) is the URDF child link of the j-th movable joint, with every link rigidly
// attached to it folded in; body 0 is base_link (fixed, never moves).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ident {

enum class JointType { kRevolute, kPrismatic };

/// Per-joint drive description from robot.yaml.
struct JointDrive {
  std::string name;
  std::optional<double> gear_ratio;       ///< rho, -
  std::optional<double> torque_constant;  ///< K_T on the motor side, N·m/A
  std::optional<double> drive_gain;       ///< N·m/A at the joint, given directly
  double armature = 0.0;                  ///< reflected rotor inertia, kg·m² (or kg)
  std::optional<double> torque_limit;     ///< rated torque, N·m

  /// Joint torque per ampere of motor current: drive_gain, or gear_ratio * torque_constant.
  /// Empty when neither is given.
  [[nodiscard]] std::optional<double> current_gain() const;
};

/// One moving body of the reduced chain (after folding fixed joints).
struct BodyInfo {
  std::string link;                       ///< URDF link whose frame is the body frame
  std::vector<std::string> folded_links;  ///< other URDF links rigidly attached and folded in
  std::string joint;                      ///< movable joint that moves this body
  JointType type = JointType::kRevolute;
  Eigen::Vector3d axis_in_parent = Eigen::Vector3d::UnitZ();  ///< joint axis in body j-1 frame
  Eigen::Isometry3d parent_to_joint =
      Eigen::Isometry3d::Identity();                      ///< body j-1 -> joint frame at q=0
  double mass = 0.0;                                      ///< kg, with folded links
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          ///< m, in body frame
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  ///< kg·m², about com, body axes
  std::optional<double> lower, upper;                     ///< joint limits from the URDF, if any
  std::optional<double> velocity_limit, effort_limit;
};

/// pi = [m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz] of a body with mass `mass` (kg),
/// centre of mass `com` (m) and inertia about the centre of mass `inertia_com` (kg·m²), all in
/// one frame; the inertia in pi is about that frame's origin: I_O = I_C + m ([c]^T [c]).
[[nodiscard]] Eigen::Matrix<double, 10, 1> body_inertial_parameters(
    double mass, const Eigen::Vector3d& com, const Eigen::Matrix3d& inertia_com);

class RobotModel {
 public:
  /// Loads robot.yaml and the URDF it names (relative paths are relative to robot.yaml).
  /// @throws InputError "path:line:column: ..." for a malformed robot.yaml, unknown key, bad URDF,
  ///         missing link, a chain that does not connect base_link to tip_link, joint names or
  ///         count that do not match the chain, non-positive mass, non-physical inertia.
  static RobotModel load(const std::string& robot_yaml);

  [[nodiscard]] int dof() const;
  [[nodiscard]] const std::string& robot_yaml_path() const;
  [[nodiscard]] const std::string& urdf_path() const;
  [[nodiscard]] const std::string& base_link() const;
  [[nodiscard]] const std::string& tip_link() const;
  [[nodiscard]] const Eigen::Vector3d& gravity() const;  ///< m/s², base frame
  [[nodiscard]] const std::vector<JointDrive>& drives() const;
  [[nodiscard]] const std::vector<BodyInfo>& bodies() const;  ///< size dof(), bodies 1..n
  /// Transform from body n's frame to tip_link's frame (identity when tip_link is body n's link).
  [[nodiscard]] const Eigen::Isometry3d& tip_offset() const;
  [[nodiscard]] double total_mass() const;  ///< kg, moving bodies only
  /// Sum of the distances between consecutive joint origins and the tip: an upper bound of reach,
  /// m.
  [[nodiscard]] double reach() const;
  /// Per-joint current gain (N·m/A) or NaN where robot.yaml gives none.
  [[nodiscard]] Eigen::VectorXd current_gains() const;
  /// Returns when every joint has a current gain. Else throws InputError naming robot.yaml, the
  /// file to fix, at the first joint without one: "robot.yaml:7:5: key 'joints[0]': joint
  /// 'joint1' has no drive gain (give gear_ratio and torque_constant, or drive_gain, N·m/A):
  /// <needed_for>", e.g. needed_for = "log.csv has motor currents".
  void require_current_gains(const std::string& needed_for) const;
  /// Armature per joint, kg·m².
  [[nodiscard]] Eigen::VectorXd armature() const;
  /// Things the loader did that a user should know (folded movable side branches, ...).
  [[nodiscard]] const std::vector<std::string>& notes() const;

  /// This robot with a rigid payload fixed to the tip link: mass (kg), centre of mass (tip
  /// frame, m) and inertia about the centre of mass (tip axes, kg·m²), folded into body n.
  /// @throws InputError for a negative mass or a non-physical inertia.
  [[nodiscard]] RobotModel with_payload(double mass, const Eigen::Vector3d& com,
                                        const Eigen::Matrix3d& inertia_com) const;

  /// This robot with every armature set to 0: the LINK-side dynamics (M(q) without the rotor
  /// inertia), which a joint torque sensor after the gear sees: M q'' + C dq + g = tau_J + tau_c.
  [[nodiscard]] RobotModel without_armature() const;

  /// Inertial parameters of every body and the armature of every joint, stacked (size 11 n):
  ///   [pi_1, ..., pi_n, Ia_1, ..., Ia_n],
  ///   pi_k = [m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz]  (kg, kg·m, kg·m²)
  /// with the first moment m c and the inertia I about body k's frame ORIGIN, in body k's axes
  /// (docs/dynamics.md). Every dynamic quantity is linear in this vector.
  [[nodiscard]] Eigen::VectorXd inertial_parameters() const;

  /// This robot with every body's inertial and every joint's armature replaced by `pi` (layout of
  /// inertial_parameters()); kinematics, drives and limits unchanged.
  /// @throws std::invalid_argument for a size other than 11 n, a non-finite entry, a mass <= 0, an
  ///         inertia about the centre of mass that is not positive semi-definite, or a negative
  ///         armature (the message names the body).
  [[nodiscard]] RobotModel with_inertial_parameters(const Eigen::VectorXd& pi) const;

  struct Impl;
  [[nodiscard]] const Impl& impl() const { return *impl_; }

 private:
  explicit RobotModel(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<const Impl> impl_;
};

}  // namespace ident
