#define BOOST_TEST_MODULE variant
#include <boost/test/unit_test.hpp>

#include <string>
#include <vector>

#include "hzd/robot_model.hpp"
#include "hzd/variant.hpp"

using hzd::PhaseKind;
using hzd::Variant;

BOOST_AUTO_TEST_CASE(stored_strings_parse_and_print_back) {
  for (const std::string s : {"1d-time", "2d-time", "1d-state+", "1d-state-", "2d-state+", "2d-state-"}) {
    const Variant v = Variant::parse(s);
    BOOST_TEST(v.valid());
    BOOST_TEST(v.str() == s);
  }
  const Variant v = Variant::parse("2d-state-");
  BOOST_TEST(v.domains == 2);
  BOOST_TEST(v.twoDomain());
  BOOST_TEST((v.phase == PhaseKind::State));
  BOOST_TEST(v.direction == -1);
  const Variant t = Variant::parse("1d-time");
  BOOST_TEST(t.domains == 1);
  BOOST_TEST((t.phase == PhaseKind::Time));
  BOOST_TEST(t.direction == 0);
  BOOST_TEST(!Variant::parse("").valid());  // a result that no solve made
  BOOST_TEST(Variant().str() == "");
}

BOOST_AUTO_TEST_CASE(malformed_strings_are_refused) {
  for (const std::string s : {"3d-time", "1d-", "1d-state", "1d-state*", "2d_time", "time", "1d-time+"})
    BOOST_CHECK_THROW(Variant::parse(s), hzd::ModelError);
}

BOOST_AUTO_TEST_CASE(can_warm_same_variant_or_a_lift) {
  const Variant one = Variant::parse("1d-state+"), two = Variant::parse("2d-state+");
  BOOST_TEST(one.canWarm(one));
  BOOST_TEST(two.canWarm(two));
  BOOST_TEST(two.canWarm(one));  // through the lift
  BOOST_TEST(two.liftsFrom(one));
  BOOST_TEST(!two.liftsFrom(two));
  BOOST_TEST(!one.canWarm(two));  // no way down
  BOOST_TEST(!two.canWarm(Variant::parse("1d-state-")));  // other direction
  BOOST_TEST(!two.canWarm(Variant::parse("1d-time")));    // other phase
  BOOST_TEST(!Variant::parse("2d-time").canWarm(Variant::parse("2d-state+")));
  BOOST_TEST(Variant::parse("2d-time").canWarm(Variant::parse("1d-time")));
  BOOST_TEST(!one.canWarm(Variant()));
  BOOST_TEST(!Variant().canWarm(Variant()));
  BOOST_TEST((one.withDomains(2) == two));
}

BOOST_AUTO_TEST_CASE(function_names_are_the_stored_instance_names) {
  BOOST_TEST(Variant::parse("2d-state+").functionName("gait") == "gait_2d_state_fwd");
  BOOST_TEST(Variant::parse("1d-state-").functionName("split") == "split_1d_state_bwd");
  BOOST_TEST(Variant::parse("1d-time").functionName("gait_warm") == "gait_warm_1d_time");
  BOOST_TEST(hzd::toString(hzd::StartKind::NewCommand) == "new-command");
}
