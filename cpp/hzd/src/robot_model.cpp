#include "hzd/robot_model.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/joint/joint-composite.hpp>
#include <pinocchio/multibody/joint/joint-spherical-ZYX.hpp>
#include <pinocchio/multibody/joint/joint-translation.hpp>
#include <pinocchio/parsers/urdf.hpp>

namespace hzd {
namespace {

std::string join(const std::vector<std::string>& names) {
  std::ostringstream os;
  for (std::size_t i = 0; i < names.size(); ++i) os << (i ? ", " : "") << names[i];
  return os.str();
}

void checkJoints(const std::vector<std::string>& have, const std::vector<std::string>& want,
                 const std::string& path) {
  if (want.empty() || have == want) return;
  std::vector<std::string> missing, extra;
  for (const auto& n : want)
    if (std::find(have.begin(), have.end(), n) == have.end()) missing.push_back(n);
  for (const auto& n : have)
    if (std::find(want.begin(), want.end(), n) == want.end()) extra.push_back(n);
  std::ostringstream os;
  os << path << ": robot does not have the expected joints";
  if (!missing.empty()) os << "; missing: " << join(missing);
  if (!extra.empty()) os << "; unexpected: " << join(extra);
  if (missing.empty() && extra.empty()) os << "; order differs (got " << join(have) << ")";
  throw ModelError(os.str());
}

}  // namespace

RobotModel RobotModel::fromUrdf(const std::string& urdf_path,
                                const std::vector<std::string>& required_joints,
                                const Eigen::VectorXd& armature) {
  {
    std::ifstream f(urdf_path);
    if (!f.good()) throw ModelError(urdf_path + ": no such file");
  }
  RobotModel robot;
  robot.urdf_path = urdf_path;
  pinocchio::JointModelComposite base;
  base.addJoint(pinocchio::JointModelTranslation());
  base.addJoint(pinocchio::JointModelSphericalZYX());
  try {
    pinocchio::urdf::buildModel(urdf_path, base, "root", robot.model);
  } catch (const std::exception& e) {
    std::string msg = e.what();
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    throw ModelError(urdf_path + ": malformed URDF (" + msg + ")");
  }
  const auto& m = robot.model;
  for (pinocchio::JointIndex j = 2; j < static_cast<pinocchio::JointIndex>(m.njoints); ++j) {
    if (m.joints[j].nv() != 1)
      throw ModelError(urdf_path + ": joint '" + m.names[j] +
                       "' is not a 1-DoF joint (only revolute/prismatic are supported)");
    robot.joint_names.push_back(m.names[j]);
  }
  if (robot.joint_names.empty()) throw ModelError(urdf_path + ": robot has no actuated joints");
  checkJoints(robot.joint_names, required_joints, urdf_path);
  if (armature.size() != 0) {
    if (armature.size() != robot.nu())
      throw ModelError(urdf_path + ": armature has " + std::to_string(armature.size()) +
                       " entries for " + std::to_string(robot.nu()) + " joints");
    robot.model.armature.setZero();
    robot.model.armature.tail(robot.nu()) = armature;
  }
  return robot;
}

int RobotModel::jointIndex(const std::string& name) const {
  auto it = std::find(joint_names.begin(), joint_names.end(), name);
  if (it == joint_names.end()) throw ModelError("unknown joint '" + name + "'");
  return static_cast<int>(it - joint_names.begin());
}

bool RobotModel::hasFrame(const std::string& name) const { return model.existFrame(name); }

pinocchio::FrameIndex RobotModel::frameId(const std::string& name) const {
  if (!model.existFrame(name)) throw ModelError(urdf_path + ": robot has no frame '" + name + "'");
  return model.getFrameId(name);
}

Eigen::VectorXd RobotModel::positionLower() const {
  return model.lowerPositionLimit.tail(nu());
}
Eigen::VectorXd RobotModel::positionUpper() const {
  return model.upperPositionLimit.tail(nu());
}
Eigen::VectorXd RobotModel::velocityLimit() const { return model.velocityLimit.tail(nu()); }
Eigen::VectorXd RobotModel::effortLimit() const { return model.effortLimit.tail(nu()); }
Eigen::VectorXd RobotModel::armature() const { return model.armature.tail(nu()); }

Eigen::VectorXd RobotModel::neutral() const { return Eigen::VectorXd::Zero(model.nq); }

Eigen::VectorXd RobotModel::configuration(const Eigen::VectorXd& joints,
                                          const Eigen::VectorXd& base) const {
  if (joints.size() != nu() || base.size() != kBaseDofs)
    throw ModelError("configuration: expected " + std::to_string(nu()) + " joints and 6 base "
                     "coordinates, got " + std::to_string(joints.size()) + " and " +
                     std::to_string(base.size()));
  Eigen::VectorXd q(model.nq);
  q << base, joints;
  return q;
}

Eigen::MatrixXd RobotModel::actuationMatrix() const {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(model.nv, nu());
  B.bottomRows(nu()).setIdentity();
  return B;
}

double RobotModel::totalMass() const { return pinocchio::computeTotalMass(model); }

ModelSummary summarize(const RobotModel& robot, const std::string& top_frame,
                       const std::vector<std::string>& foot_frames,
                       const Eigen::VectorXd& joints) {
  ModelSummary s;
  s.urdf_path = robot.urdf_path;
  s.nq = robot.nq();
  s.nv = robot.nv();
  s.nu = robot.nu();
  s.joint_names = robot.joint_names;
  s.lower = robot.positionLower();
  s.upper = robot.positionUpper();
  s.velocity = robot.velocityLimit();
  s.effort = robot.effortLimit();
  s.armature = robot.armature();
  const auto& m = robot.model;
  // Name each joint's body after its URDF link (the first BODY frame on that joint).
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(m.njoints); ++j) {
    std::string link = m.names[j];
    for (const auto& f : m.frames)
      if (f.type == pinocchio::BODY && f.parentJoint == j) {
        link = f.name;
        break;
      }
    s.bodies.push_back({link, m.inertias[j].mass()});
  }
  s.total_mass = robot.totalMass();

  const Eigen::VectorXd q = joints.size() ? robot.configuration(joints) : robot.neutral();
  pinocchio::Data data(m);
  pinocchio::framesForwardKinematics(m, data, q);
  const auto top = robot.frameId(top_frame);
  if (foot_frames.empty()) throw ModelError("summarize: no foot frames given");
  double ground = std::numeric_limits<double>::infinity();
  for (const auto& f : foot_frames)
    ground = std::min(ground, data.oMf[robot.frameId(f)].translation().z());
  s.height = data.oMf[top].translation().z() - ground;
  s.com_height = pinocchio::centerOfMass(m, data, q).z() - ground;
  return s;
}

}  // namespace hzd
