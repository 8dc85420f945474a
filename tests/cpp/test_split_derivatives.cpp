#define BOOST_TEST_MODULE split_derivatives
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <random>
#include <vector>

#include <casadi/casadi.hpp>

#include "hzd/node_kernels.hpp"
#include "hzd/split_derivatives.hpp"

using casadi::DM;
using casadi::Function;
using casadi::Slice;
using casadi::Sparsity;
using casadi::SX;

namespace {

/// A toy node function with two inputs and two outputs:
/// node(a (2), b (1)) = ([a0 sin b; a1^2 + b], a0 a1 b).
Function toyNode() {
  const SX a = SX::sym("a", 2), b = SX::sym("b");
  return Function("node", {a, b},
                  {SX::vertcat({a(0) * sin(b), a(1) * a(1) + b}), a(0) * a(1) * b});
}

/// The test NLP in x (dim 5), p (dim 1), called at K = 2 nodes with affine inputs
///   z_0 = [2 x0; x1; 0.5 x2 + 1],  z_1 = [x3; x2 - x3; x4 p-free]  (Z = B x + z0),
/// and constraints g = g_rest(x) + A Y, Y = [node(z_0); node(z_1)] (dim 6):
///   g0 = x0^2 x4 + 3 Y0 - Y4,  g1 = sin(x1) p + 0.5 Y2,  g2 = Y1 + Y5 + Y4,  g3 = x2 x3.
struct Toy {
  SX x = SX::sym("x", 5), p = SX::sym("p", 1);
  DM A, B, z0;
  SX Z, f, g_rest, g_full;
  Toy() {
    B = DM::zeros(6, 5);
    B(0, 0) = 2, B(1, 1) = 1, B(2, 2) = 0.5, B(3, 3) = 1, B(4, 2) = 1, B(4, 3) = -1, B(5, 4) = 1;
    B = sparsify(B);
    z0 = DM::zeros(6);
    z0(2) = 1;
    A = DM::zeros(4, 6);
    A(0, 0) = 3, A(0, 4) = -1, A(1, 2) = 0.5, A(2, 1) = 1, A(2, 5) = 1, A(2, 4) = 1;
    A = sparsify(A);
    Z = SX::mtimes(SX(B), x) + SX(z0);
    const Function node = toyNode();
    std::vector<SX> ys;
    for (int k = 0; k < 2; ++k) {
      const std::vector<SX> out = node(std::vector<SX>{Z(Slice(3 * k, 3 * k + 2)), Z(3 * k + 2)});
      ys.push_back(SX::vertcat(out));
    }
    const SX Y = SX::vertcat(ys);
    g_rest = SX::vertcat({x(0) * x(0) * x(4), sin(x(1)) * p, 0, x(2) * x(3)});
    g_full = g_rest + SX::mtimes(SX(A), Y);
    f = x(0) * x(0) + x(1) * x(2) * p;
  }
  hzd::SplitDerivatives split(const hzd::NodeKernels& k, const Sparsity& mask = Sparsity()) const {
    const Function rest("rest", {x, p}, {f, g_rest}, {"x", "p"}, {"f", "g"});
    return hzd::SplitDerivatives(
        "toy", Function("zfun", {x, p}, {Z}), A, B, {hzd::NodeBlock{k, 2, 0, 0}},
        rest.factory("rj", {"x", "p"}, {"g", "jac:g:x"}),
        rest.factory("rh", {"x", "p", "lam:f", "lam:g"}, {"triu:hess:gamma:x:x"}, {{"gamma", {"f", "g"}}}),
        mask);
  }
};

std::vector<double> randomVector(int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> d(0.0, 1.0);
  std::vector<double> v(n);
  for (auto& e : v) e = d(gen);
  return v;
}

double maxAbsDiff(const DM& a, const DM& b) {
  return static_cast<double>(DM::norm_inf(DM::densify(a) - DM::densify(b)));
}

}  // namespace

BOOST_AUTO_TEST_CASE(vm_kernels_stack_inputs_and_outputs) {
  const hzd::NodeKernels k = hzd::vmKernels(toyNode());
  BOOST_TEST(k.nz == 3);
  BOOST_TEST(k.ny == 3);
  BOOST_TEST(!k.compiled);
  // At z = (a0, a1, b) = (2, 3, 0.5): y = (2 sin .5, 9.5, 3); dy/dz by hand.
  const std::vector<DM> out = k.jac(std::vector<DM>{DM(std::vector<double>{2, 3, 0.5})});
  const double s = std::sin(0.5), c = std::cos(0.5);
  const DM y_ref = DM(std::vector<double>{2 * s, 9.5, 3});
  DM J_ref = DM::zeros(3, 3);
  J_ref(0, 0) = s, J_ref(0, 2) = 2 * c, J_ref(1, 1) = 6, J_ref(1, 2) = 1;
  J_ref(2, 0) = 1.5, J_ref(2, 1) = 1.0, J_ref(2, 2) = 6;
  BOOST_TEST(maxAbsDiff(out[0], y_ref) < 1e-14);
  BOOST_TEST(maxAbsDiff(out[1], J_ref) < 1e-14);
  // Hessian of w'y with w = (1, 0, 0): d2(a0 sin b) = [0 . cos b; . 0 0; cos b 0 -a0 sin b].
  const DM H = k.hess(std::vector<DM>{DM(std::vector<double>{2, 3, 0.5}), DM(std::vector<double>{1, 0, 0})})[0];
  BOOST_TEST(H.sparsity().is_triu());
  DM H_ref = DM::zeros(3, 3);
  H_ref(0, 2) = c, H_ref(2, 2) = -2 * s;
  BOOST_TEST(maxAbsDiff(H, H_ref) < 1e-14);
}

BOOST_AUTO_TEST_CASE(assembled_derivatives_equal_the_whole_graphs) {
  const Toy t;
  const hzd::SplitDerivatives s = t.split(hzd::vmKernels(toyNode()));
  const Function jac_ref("jr", {t.x, t.p}, {t.g_full, SX::jacobian(t.g_full, t.x)});
  const SX lf = SX::sym("lf"), lg = SX::sym("lg", 4);
  const Function hess_ref("hr", {t.x, t.p, lf, lg},
                          {SX::triu(SX::hessian(lf * t.f + SX::dot(lg, t.g_full), t.x))});
  for (unsigned seed = 0; seed < 5; ++seed) {
    const DM x = DM(randomVector(5, seed)), p = DM(randomVector(1, 100 + seed));
    const DM lam_f = DM(0.3 + seed), lam_g = DM(randomVector(4, 200 + seed));
    const std::vector<DM> a = s.jacobian()(std::vector<DM>{x, p});
    const std::vector<DM> b = jac_ref(std::vector<DM>{x, p});
    BOOST_TEST(maxAbsDiff(a[0], b[0]) < 1e-13);
    BOOST_TEST(maxAbsDiff(a[1], b[1]) < 1e-13);
    const DM ha = s.hessian()(std::vector<DM>{x, p, lam_f, lam_g})[0];
    const DM hb = hess_ref(std::vector<DM>{x, p, lam_f, lam_g})[0];
    BOOST_TEST(ha.sparsity().is_triu());
    BOOST_TEST(maxAbsDiff(ha, hb) < 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(mask_drops_structural_zeros_only) {
  const Toy t;
  // A mask without row 3 (g3 = x2 x3 is not node-dependent) and without (g0, x3): entries
  // outside it are dropped from the pattern, the others keep their values.
  Sparsity mask = SX::jacobian_sparsity(t.g_full, t.x);
  const Sparsity full = mask;
  std::vector<casadi_int> r, c;
  mask.get_triplet(r, c);
  std::vector<casadi_int> rk, ck;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (r[i] != 3) rk.push_back(r[i]), ck.push_back(c[i]);
  mask = Sparsity::triplet(4, 5, rk, ck);
  const hzd::SplitDerivatives unmasked = t.split(hzd::vmKernels(toyNode()));
  const hzd::SplitDerivatives masked = t.split(hzd::vmKernels(toyNode()), mask);
  BOOST_TEST(unmasked.jacobian().sparsity_out(1) == full);
  BOOST_TEST(masked.jacobian().sparsity_out(1) == mask);
  const DM x = DM(randomVector(5, 7)), p = DM(1.5);
  const DM Ju = unmasked.jacobian()(std::vector<DM>{x, p})[1];
  const DM Jm = masked.jacobian()(std::vector<DM>{x, p})[1];
  DM expected = DM::densify(Ju);
  expected(3, Slice()) = 0;
  BOOST_TEST(maxAbsDiff(Jm, expected) < 1e-15);
}
