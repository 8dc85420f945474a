#define BOOST_TEST_MODULE robot_model
#include <boost/test/unit_test.hpp>

#include <fstream>

#include "hzd/robot_model.hpp"

using hzd::ModelError;
using hzd::RobotModel;

namespace {
bool exists(const char* p) { return std::ifstream(p).good(); }
std::string data(const std::string& f) { return std::string(GAITOPT_TEST_DATA) + "/" + f; }
}  // namespace

BOOST_AUTO_TEST_CASE(floating_base_layout) {
  const auto r = RobotModel::fromUrdf(data("two_link.urdf"));
  BOOST_TEST(r.nu() == 1);
  BOOST_TEST(r.nq() == 7);  // 3 translation + 3 Euler + 1 joint
  BOOST_TEST(r.nv() == 7);
  BOOST_TEST(r.joint_names.at(0) == "hinge");
  BOOST_TEST(r.totalMass() == 3.0, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(r.effortLimit()[0] == 50.0);
  BOOST_TEST(r.positionUpper()[0] == 1.5);
  const Eigen::MatrixXd B = r.actuationMatrix();
  BOOST_TEST(B.rows() == 7);
  BOOST_TEST(B(6, 0) == 1.0);
  BOOST_TEST(B.topRows(6).norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(summary_height_and_mass) {
  const auto r = RobotModel::fromUrdf(data("two_link.urdf"));
  const auto s = hzd::summarize(r, "tip", {"base"});
  BOOST_TEST(s.height == 0.5, boost::test_tools::tolerance(1e-12));
  // CoM: (2 * 0.1 + 1 * 0.35) / 3
  BOOST_TEST(s.com_height == 0.55 / 3.0, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(s.total_mass == 3.0, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(armature_is_applied) {
  Eigen::VectorXd arm(1);
  arm << 0.05;
  const auto r = RobotModel::fromUrdf(data("two_link.urdf"), {}, arm);
  BOOST_TEST(r.armature()[0] == 0.05);
  BOOST_CHECK_THROW(RobotModel::fromUrdf(data("two_link.urdf"), {}, Eigen::VectorXd::Ones(3)),
                    ModelError);
}

BOOST_AUTO_TEST_CASE(bad_input_is_one_line_model_error) {
  for (const std::string& path : {data("no_such.urdf"), data("malformed.urdf")}) {
    try {
      RobotModel::fromUrdf(path);
      BOOST_FAIL("expected ModelError for " + path);
    } catch (const ModelError& e) {
      const std::string msg = e.what();
      BOOST_TEST(msg.find('\n') == std::string::npos);
      BOOST_TEST(msg.find(path) != std::string::npos);
    }
  }
  try {
    RobotModel::fromUrdf(data("two_link.urdf"), {"hinge", "knee"});
    BOOST_FAIL("expected ModelError for missing joint");
  } catch (const ModelError& e) {
    BOOST_TEST(std::string(e.what()).find("missing: knee") != std::string::npos);
  }
  BOOST_CHECK_THROW(RobotModel::fromUrdf(data("two_link.urdf")).frameId("nope"), ModelError);
}

BOOST_AUTO_TEST_CASE(bundled_humanoid) {
  BOOST_TEST_REQUIRE(exists(GAITOPT_TEST_ROBOT));
  const auto r = RobotModel::fromUrdf(GAITOPT_TEST_ROBOT);
  BOOST_TEST(r.nu() == 23);
  BOOST_TEST(r.nq() == 29);
  BOOST_TEST(r.totalMass() == 65.0, boost::test_tools::tolerance(1e-9));
  const auto s = hzd::summarize(r, "head_top", {"left_sole", "right_sole"});
  BOOST_TEST(std::abs(s.height - 1.62) <= 0.01);
  BOOST_TEST(s.com_height > 0.4 * s.height);
  BOOST_TEST(s.com_height < 0.6 * s.height);
}
