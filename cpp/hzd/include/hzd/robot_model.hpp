// gaitopt HZD core: the robot model as the optimizer sees it.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <pinocchio/multibody/model.hpp>

namespace hzd {

/// Raised for any problem with a robot description: missing file, malformed URDF,
/// missing joints or frames. The message is one line, fit to show a user as is.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Number of floating-base coordinates: world translation (x, y, z) then ZYX Euler angles
/// (yaw, pitch, roll). With this base nq == nv and qdot == v, which keeps collocation
/// defects linear in (q, v); the Euler singularity (pitch = +-pi/2) is far from walking.
constexpr int kBaseDofs = 6;

/// A floating-base robot loaded from a URDF.
///
/// The base joint is a Pinocchio composite `root` = Translation + SphericalZYX, so
///   q = [p_base (3), yaw, pitch, roll, q_joints (nu)]  dim nq = 6 + nu
///   v = [dp_base (3, world frame), d(yaw, pitch, roll) (3), dq_joints (nu)]  dim nv = nq
/// and the actuated joints are the URDF's revolute joints in Pinocchio's (depth-first) order.
struct RobotModel {
  pinocchio::Model model;                ///< Pinocchio model (double), with armature set.
  std::vector<std::string> joint_names;  ///< actuated joints in model order, dim nu
  std::string urdf_path;                 ///< file it was loaded from

  /// Load `urdf_path`, add the floating base and check the robot.
  /// required_joints: if non-empty, the URDF must have exactly these actuated joints in
  ///   this order (a mismatch names the missing / unexpected / misordered joints).
  /// armature: rotor inertia per actuated joint (dim nu, or empty for zero): URDF cannot
  ///   carry it, so it comes from the robot's parameter file.
  /// Throws ModelError with a one-line message.
  static RobotModel fromUrdf(const std::string& urdf_path,
                             const std::vector<std::string>& required_joints = {},
                             const Eigen::VectorXd& armature = Eigen::VectorXd());

  int nq() const { return model.nq; }
  int nv() const { return model.nv; }
  int nu() const { return static_cast<int>(joint_names.size()); }

  /// Index of an actuated joint in [0, nu); throws ModelError if unknown.
  int jointIndex(const std::string& name) const;
  /// Pinocchio frame id; throws ModelError naming the frame if absent.
  pinocchio::FrameIndex frameId(const std::string& name) const;
  bool hasFrame(const std::string& name) const;

  /// Joint limits of the actuated joints, dim nu each.
  Eigen::VectorXd positionLower() const;
  Eigen::VectorXd positionUpper() const;
  Eigen::VectorXd velocityLimit() const;
  Eigen::VectorXd effortLimit() const;
  Eigen::VectorXd armature() const;

  /// Configuration with the base at the origin, zero Euler angles and zero joints, dim nq.
  Eigen::VectorXd neutral() const;
  /// Full configuration from joint positions (dim nu) with the base at `base` (dim 6).
  Eigen::VectorXd configuration(const Eigen::VectorXd& joints,
                                const Eigen::VectorXd& base = Eigen::VectorXd::Zero(6)) const;
  /// Actuation matrix B (nv x nu): tau = B u puts joint torques on the joint rows.
  Eigen::MatrixXd actuationMatrix() const;
  double totalMass() const;
};

/// One body of the model and its mass.
struct BodyMass {
  std::string name;
  double mass;
};

/// What `gaitopt model` prints, all computed here with Pinocchio.
struct ModelSummary {
  std::string urdf_path;
  int nq = 0, nv = 0, nu = 0;
  std::vector<std::string> joint_names;          ///< dim nu
  Eigen::VectorXd lower, upper, velocity, effort, armature;  ///< dim nu each
  std::vector<BodyMass> bodies;                  ///< one per Pinocchio joint body (base first)
  double total_mass = 0.0;
  double height = 0.0;      ///< top_frame z - lowest foot frame z at `q`
  double com_height = 0.0;  ///< CoM z - lowest foot frame z at `q`
};

/// Summarise `robot` at joint positions `joints` (dim nu; empty = zero configuration).
/// top_frame and foot_frames name frames of the model; throws ModelError if absent.
ModelSummary summarize(const RobotModel& robot, const std::string& top_frame,
                       const std::vector<std::string>& foot_frames,
                       const Eigen::VectorXd& joints = Eigen::VectorXd());

}  // namespace hzd
