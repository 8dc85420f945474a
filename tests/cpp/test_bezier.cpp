#define BOOST_TEST_MODULE bezier
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <casadi/casadi.hpp>

#include "hzd/bezier.hpp"

namespace {

std::vector<double> randomCoeffs(std::mt19937& gen, int degree) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<double> a(degree + 1);
  for (auto& x : a) x = u(gen);
  return a;
}

double value(const std::vector<double>& a, int M, double t) { return hzd::bezier(a, M, t)[0]; }

}  // namespace

BOOST_AUTO_TEST_CASE(binomial_coefficients) {
  BOOST_TEST(hzd::binomial(5, 0) == 1.0);
  BOOST_TEST(hzd::binomial(5, 2) == 10.0);
  BOOST_TEST(hzd::binomial(7, 3) == 35.0);
  BOOST_TEST(hzd::binomial(6, 7) == 0.0);
  BOOST_TEST(hzd::binomial(6, -1) == 0.0);
}

BOOST_AUTO_TEST_CASE(endpoints_and_end_slopes) {
  std::mt19937 gen(1);
  for (int M = 1; M <= 7; ++M) {
    const auto a = randomCoeffs(gen, M);
    const auto b0 = hzd::bezier(a, M, 0.0), b1 = hzd::bezier(a, M, 1.0);
    BOOST_TEST(b0[0] == a[0], boost::test_tools::tolerance(1e-14));
    BOOST_TEST(b1[0] == a[M], boost::test_tools::tolerance(1e-14));
    // b'(0) = M (a1 - a0), b'(1) = M (aM - aM-1)
    BOOST_TEST(b0[1] == M * (a[1] - a[0]), boost::test_tools::tolerance(1e-13));
    BOOST_TEST(b1[1] == M * (a[M] - a[M - 1]), boost::test_tools::tolerance(1e-13));
    if (M >= 2) {
      // b''(0) = M (M-1) (a2 - 2 a1 + a0)
      BOOST_TEST(b0[2] == M * (M - 1) * (a[2] - 2 * a[1] + a[0]),
                 boost::test_tools::tolerance(1e-13));
    } else {
      BOOST_TEST(b0[2] == 0.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(hand_computed_cubic) {
  // alpha = (0, 1, 3, 2), M = 3 at tau = 0.5:
  // b = (0 + 3*1 + 3*3 + 2) / 8 = 14/8; b' = 3 * (1 + 2*2 + (-1)) / 4 = 3;
  // b'' = 6 * ((3 - 2 + 0) * 0.5 + (2 - 6 + 1) * 0.5) = -6.
  const std::vector<double> a{0.0, 1.0, 3.0, 2.0};
  const auto b = hzd::bezier(a, 3, 0.5);
  BOOST_TEST(b[0] == 1.75, boost::test_tools::tolerance(1e-14));
  BOOST_TEST(b[1] == 3.0, boost::test_tools::tolerance(1e-14));
  BOOST_TEST(b[2] == -6.0, boost::test_tools::tolerance(1e-14));
}

BOOST_AUTO_TEST_CASE(derivatives_match_finite_differences) {
  std::mt19937 gen(2);
  std::uniform_real_distribution<double> ut(0.05, 0.95);
  for (int M : {5, 6, 7}) {
    for (int trial = 0; trial < 10; ++trial) {
      const auto a = randomCoeffs(gen, M);
      const double t = ut(gen), h = 1e-5;
      const auto b = hzd::bezier(a, M, t);
      const auto bp = hzd::bezier(a, M, t + h), bm = hzd::bezier(a, M, t - h);
      const double d1 = (bp[0] - bm[0]) / (2 * h);
      const double d2 = (bp[0] - 2 * b[0] + bm[0]) / (h * h);
      const double d2_from_d1 = (bp[1] - bm[1]) / (2 * h);
      BOOST_TEST(std::abs(b[1] - d1) <= 1e-7 * (1 + std::abs(b[1])));
      BOOST_TEST(std::abs(b[2] - d2) <= 1e-3 * (1 + std::abs(b[2])));
      BOOST_TEST(std::abs(b[2] - d2_from_d1) <= 1e-7 * (1 + std::abs(b[2])));
    }
  }
}

BOOST_AUTO_TEST_CASE(constant_coefficients_give_constant_curve) {
  for (int M : {1, 5, 6, 7}) {
    const std::vector<double> a(M + 1, 0.7);
    for (double t : {0.0, 0.13, 0.5, 0.77, 1.0}) {
      const auto b = hzd::bezier(a, M, t);
      BOOST_TEST(b[0] == 0.7, boost::test_tools::tolerance(1e-13));
      BOOST_TEST(std::abs(b[1]) <= 1e-13);
      BOOST_TEST(std::abs(b[2]) <= 1e-12);
    }
  }
  // Linear coefficients i / M reproduce b(tau) = tau (linear precision).
  for (int M : {5, 6, 7}) {
    std::vector<double> a(M + 1);
    for (int i = 0; i <= M; ++i) a[i] = static_cast<double>(i) / M;
    for (double t : {0.0, 0.3, 0.9}) {
      const auto b = hzd::bezier(a, M, t);
      BOOST_TEST(b[0] == t, boost::test_tools::tolerance(1e-13));
      BOOST_TEST(b[1] == 1.0, boost::test_tools::tolerance(1e-13));
      BOOST_TEST(std::abs(b[2]) <= 1e-12);
    }
  }
}

BOOST_AUTO_TEST_CASE(curve_in_convex_hull) {
  std::mt19937 gen(3);
  for (int M : {5, 6, 7}) {
    for (int trial = 0; trial < 5; ++trial) {
      const auto a = randomCoeffs(gen, M);
      const double lo = *std::min_element(a.begin(), a.end());
      const double hi = *std::max_element(a.begin(), a.end());
      for (int k = 0; k <= 200; ++k) {
        const double b = value(a, M, k / 200.0);
        BOOST_TEST(b >= lo - 1e-12);
        BOOST_TEST(b <= hi + 1e-12);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(fit_reproduces_exact_bezier) {
  std::mt19937 gen(4);
  for (int M : {5, 6, 7}) {
    const auto a = randomCoeffs(gen, M);
    for (int n : {M + 1, 3 * M}) {  // exactly determined and over-determined
      std::vector<double> tau(n), val(n);
      for (int k = 0; k < n; ++k) {
        tau[k] = k / (n - 1.0);
        val[k] = value(a, M, tau[k]);
      }
      const auto fit = hzd::fitBezier(tau, val, M);
      BOOST_TEST_REQUIRE(static_cast<int>(fit.size()) == M + 1);
      for (int i = 0; i <= M; ++i) BOOST_TEST(std::abs(fit[i] - a[i]) <= 1e-10);
    }
  }
}

BOOST_AUTO_TEST_CASE(fit_least_squares_of_perturbed_line) {
  // Each tau sampled twice, on the line 1 + 2 tau plus and minus 0.3: the least-squares
  // degree-1 fit is the line itself, coefficients (1, 3).
  std::vector<double> tau, val;
  for (int k = 0; k <= 10; ++k)
    for (double e : {0.3, -0.3}) {
      tau.push_back(k / 10.0);
      val.push_back(1.0 + 2.0 * k / 10.0 + e);
    }
  const auto fit = hzd::fitBezier(tau, val, 1);
  BOOST_TEST(fit[0] == 1.0, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(fit[1] == 3.0, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(fit_refuses_bad_input) {
  const std::vector<double> t5{0.0, 0.25, 0.5, 0.75, 1.0}, v5{1, 2, 3, 4, 5};
  BOOST_CHECK_THROW(hzd::fitBezier(t5, v5, 5), std::invalid_argument);  // 5 < 6 samples
  BOOST_CHECK_NO_THROW(hzd::fitBezier(t5, v5, 4));
  BOOST_CHECK_THROW(hzd::fitBezier(t5, std::vector<double>{1, 2, 3}, 2), std::invalid_argument);
  BOOST_CHECK_THROW(hzd::fitBezier(t5, v5, 0), std::invalid_argument);
  BOOST_CHECK_THROW(hzd::bezier(v5, 0, 0.5), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(symbolic_equals_numeric) {
  std::mt19937 gen(5);
  for (int M : {5, 6, 7}) {
    const auto a = randomCoeffs(gen, M);
    const casadi::SX tau = casadi::SX::sym("tau");
    casadi::SX alpha = casadi::SX::sym("alpha", M + 1);
    std::vector<casadi::SX> coeffs;
    for (int i = 0; i <= M; ++i) coeffs.push_back(alpha(i));
    const auto b = hzd::bezier<casadi::SX>(coeffs, M, tau);
    const casadi::Function f("b", {alpha, tau}, {b[0], b[1], b[2]});
    // The symbolic derivative of b must also agree with db (exact differentiation).
    const casadi::Function g("g", {alpha, tau}, {casadi::SX::jacobian(b[0], tau),
                                                 casadi::SX::jacobian(b[1], tau)});
    for (double t : {0.0, 0.21, 0.5, 0.83, 1.0}) {
      const auto bn = hzd::bezier(a, M, t);
      const auto r = f(std::vector<casadi::DM>{casadi::DM(a), casadi::DM(t)});
      const auto rg = g(std::vector<casadi::DM>{casadi::DM(a), casadi::DM(t)});
      for (int k = 0; k < 3; ++k)
        BOOST_TEST(std::abs(static_cast<double>(r[k]) - bn[k]) <= 1e-12 * (1 + std::abs(bn[k])));
      BOOST_TEST(std::abs(static_cast<double>(rg[0]) - bn[1]) <= 1e-11 * (1 + std::abs(bn[1])));
      BOOST_TEST(std::abs(static_cast<double>(rg[1]) - bn[2]) <= 1e-11 * (1 + std::abs(bn[2])));
    }
  }
}
