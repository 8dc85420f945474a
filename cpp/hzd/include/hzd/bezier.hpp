// gaitopt HZD core: Bezier polynomials of the phase, the shape of the virtual constraints.
//
// b(tau) = sum_{i=0..M} alpha_i * C(M, i) * tau^i * (1 - tau)^(M - i),  tau in [0, 1].
// Header-only and templated on the scalar (double, casadi::SX, casadi::MX).
#pragma once

#include <array>
#include <stdexcept>
#include <vector>

namespace hzd {

/// Binomial coefficient C(n, k) as a double (n <= 20 in practice).
inline double binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

/// Value and first two derivatives with respect to tau of one Bezier polynomial.
/// alpha: coefficients, dim M + 1 (M = degree >= 1); tau: phase.
/// Returns {b, db/dtau, d2b/dtau2}. Throws std::invalid_argument if degree < 1.
template <typename Scalar, typename Coeffs>
std::array<Scalar, 3> bezier(const Coeffs& alpha, int degree, const Scalar& tau) {
  const int M = degree;
  if (M < 1) throw std::invalid_argument("bezier: degree must be >= 1");
  // Bernstein basis of degree M, M-1, M-2 at tau by de Casteljau-free power form.
  auto basis = [&](int n, int i) -> Scalar {
    Scalar t_pow = Scalar(1), s_pow = Scalar(1);
    const Scalar s = Scalar(1) - tau;
    for (int j = 0; j < i; ++j) t_pow = t_pow * tau;
    for (int j = 0; j < n - i; ++j) s_pow = s_pow * s;
    return Scalar(binomial(n, i)) * t_pow * s_pow;
  };
  Scalar b = Scalar(0), db = Scalar(0), ddb = Scalar(0);
  for (int i = 0; i <= M; ++i) b = b + Scalar(alpha[i]) * basis(M, i);
  // Derivative of a Bezier curve: degree M-1 curve on the differences of its coefficients.
  for (int i = 0; i <= M - 1; ++i)
    db = db + Scalar(M) * (Scalar(alpha[i + 1]) - Scalar(alpha[i])) * basis(M - 1, i);
  if (M >= 2)
    for (int i = 0; i <= M - 2; ++i)
      ddb = ddb + Scalar(M * (M - 1)) *
                      (Scalar(alpha[i + 2]) - Scalar(2) * Scalar(alpha[i + 1]) + Scalar(alpha[i])) *
                      basis(M - 2, i);
  return {b, db, ddb};
}

/// Least-squares Bezier coefficients (dim degree + 1) that fit samples values(tau).
/// tau, values: dim n >= degree + 1 (else std::invalid_argument).
std::vector<double> fitBezier(const std::vector<double>& tau, const std::vector<double>& values,
                              int degree);

}  // namespace hzd
