#include "hzd/bezier.hpp"

#include <cmath>

#include <Eigen/Dense>

namespace hzd {

std::vector<double> fitBezier(const std::vector<double>& tau, const std::vector<double>& values,
                              int degree) {
  const int n = static_cast<int>(tau.size());
  if (degree < 1 || n < degree + 1 || values.size() != tau.size())
    throw std::invalid_argument("fitBezier: need at least degree + 1 samples of equal length");
  Eigen::MatrixXd A(n, degree + 1);
  Eigen::VectorXd b(n);
  for (int k = 0; k < n; ++k) {
    const double t = tau[k];
    for (int i = 0; i <= degree; ++i)
      A(k, i) = binomial(degree, i) * std::pow(t, i) * std::pow(1.0 - t, degree - i);
    b[k] = values[k];
  }
  const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
  return {x.data(), x.data() + x.size()};
}

}  // namespace hzd
