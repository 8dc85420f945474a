#define BOOST_TEST_MODULE stall_guard
#include <boost/test/unit_test.hpp>

#include <vector>

#include <casadi/casadi.hpp>

#include "hzd/stall_guard.hpp"

using casadi::DM;

namespace {

/// One callback call with constraint values g (bounds: g in [-1, 1] for all rows).
double call(hzd::StallGuard& guard, const std::vector<double>& g) {
  const int n = static_cast<int>(g.size());
  const std::vector<DM> out = guard(std::vector<DM>{DM::zeros(2), DM(0.0), DM(g), DM::zeros(2),
                                                    DM::zeros(n), DM::zeros(1)});
  return out.at(0).scalar();
}

hzd::StallGuard makeGuard() {
  return hzd::StallGuard("guard", 2, 3, 1, {-1, -1, -1}, {1, 1, 1}, 1e-5);
}

}  // namespace

BOOST_AUTO_TEST_CASE(violation_is_the_worst_bound_excess) {
  hzd::StallGuard guard = makeGuard();
  call(guard, {0.5, -1.25, 1.1});  // 0.25 below, 0.1 above
  call(guard, {0.0, 0.0, 0.0});
  BOOST_TEST(guard.history().size() == 2u);
  BOOST_TEST(guard.history()[0] == 0.25, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(guard.history()[1] == 0.0);
}

BOOST_AUTO_TEST_CASE(stops_after_three_flat_iterations) {
  hzd::StallGuard guard = makeGuard();
  // 0.0823 -> 0.0786 (4.5 %) -> 0.0785 -> 0.0784 -> 0.0784: the measured stall.
  const std::vector<double> v = {0.0823, 0.0786, 0.0785, 0.0784, 0.0784};
  std::vector<double> ret;
  for (double x : v) ret.push_back(call(guard, {1.0 + x, 0.0, 0.0}));
  // Flat pairs (1,2), (2,3), (3,4): the fifth call (iteration 4) stops.
  BOOST_TEST(ret == std::vector<double>({0, 0, 0, 0, 1}), boost::test_tools::per_element());
  BOOST_TEST(guard.stalled());
  guard.reset();
  BOOST_TEST(!guard.stalled());
  BOOST_TEST(guard.history().empty());
}

BOOST_AUTO_TEST_CASE(progress_converged_or_late_does_not_stop) {
  {  // decreasing by 10 % per iteration
    hzd::StallGuard guard = makeGuard();
    double x = 0.1;
    for (int i = 0; i < 12; ++i, x *= 0.9) BOOST_TEST(call(guard, {1.0 + x, 0, 0}) == 0.0);
  }
  {  // flat but below the floor (converged)
    hzd::StallGuard guard = makeGuard();
    for (int i = 0; i < 8; ++i) BOOST_TEST(call(guard, {1.0 + 1e-6, 0, 0}) == 0.0);
  }
  {  // 10 % per iteration for 12 calls, then flat: the first flat triple ends at call 15,
     // after the window (calls 1..13)
    hzd::StallGuard guard = makeGuard();
    double x = 0.1;
    for (int i = 0; i < 20; ++i) {
      BOOST_TEST(call(guard, {1.0 + x, 0, 0}) == 0.0);
      if (i < 11) x *= 0.9;
    }
    BOOST_TEST(!guard.stalled());
  }
}
