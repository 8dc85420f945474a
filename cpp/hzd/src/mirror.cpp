#include "hzd/mirror.hpp"

#include <algorithm>

namespace hzd {
namespace {

std::string swapSide(const std::string& name) {
  auto swap = [&](const std::string& a, const std::string& b) -> std::string {
    const auto pos = name.find(a);
    if (pos == std::string::npos) return {};
    std::string out = name;
    out.replace(pos, a.size(), b);
    return out;
  };
  if (auto s = swap("left", "right"); !s.empty()) return s;
  if (auto s = swap("right", "left"); !s.empty()) return s;
  return name;  // a joint on the symmetry plane maps to itself
}

bool flips(const std::string& name) {
  return name.find("roll") != std::string::npos || name.find("yaw") != std::string::npos;
}

}  // namespace

MirrorMap MirrorMap::fromJointNames(const std::vector<std::string>& names) {
  MirrorMap m;
  for (const auto& n : names) {
    const std::string partner = swapSide(n);
    const auto it = std::find(names.begin(), names.end(), partner);
    if (it == names.end()) throw ModelError("mirror map: joint '" + n + "' has no partner '" + partner + "'");
    m.perm.push_back(static_cast<int>(it - names.begin()));
    m.sign.push_back(flips(n) ? -1.0 : 1.0);
  }
  return m;
}

MirrorMap MirrorMap::fromPermutation(std::vector<int> perm, std::vector<double> sign) {
  const int n = static_cast<int>(perm.size());
  if (static_cast<int>(sign.size()) != n)
    throw ModelError("mirror map: perm has " + std::to_string(n) + " entries, sign " +
                     std::to_string(sign.size()));
  for (int i = 0; i < n; ++i) {
    if (perm[i] < 0 || perm[i] >= n) throw ModelError("mirror map: perm[" + std::to_string(i) + "] out of range");
    if (sign[i] != 1.0 && sign[i] != -1.0) throw ModelError("mirror map: sign[" + std::to_string(i) + "] is not +-1");
  }
  for (int i = 0; i < n; ++i)
    if (perm[perm[i]] != i || sign[perm[i]] != sign[i])
      throw ModelError("mirror map: not an involution at joint " + std::to_string(i));
  MirrorMap m;
  m.perm = std::move(perm);
  m.sign = std::move(sign);
  return m;
}

Eigen::VectorXd MirrorMap::joints(const Eigen::VectorXd& u) const {
  if (u.size() != static_cast<Eigen::Index>(perm.size()))
    throw ModelError("mirror map: expected " + std::to_string(perm.size()) + " joint values, got " +
                     std::to_string(u.size()));
  Eigen::VectorXd out(u.size());
  for (std::size_t i = 0; i < perm.size(); ++i) out[i] = sign[i] * u[perm[i]];
  return out;
}

Eigen::VectorXd MirrorMap::state(const Eigen::VectorXd& x) const {
  if (x.size() != kBaseDofs + static_cast<Eigen::Index>(perm.size()))
    throw ModelError("mirror map: expected a state of size " + std::to_string(kBaseDofs + perm.size()) +
                     ", got " + std::to_string(x.size()));
  Eigen::VectorXd out(x.size());
  // base: x, y, z, yaw, pitch, roll -> x, -y, z, -yaw, pitch, -roll
  out << x[0], -x[1], x[2], -x[3], x[4], -x[5], joints(x.tail(x.size() - kBaseDofs));
  return out;
}

Eigen::Matrix<double, 6, 1> MirrorMap::wrench(const Eigen::Matrix<double, 6, 1>& w) {
  Eigen::Matrix<double, 6, 1> out;
  out << w[0], -w[1], w[2], -w[3], w[4], -w[5];
  return out;
}

Eigen::MatrixXd MirrorMap::stateMatrix() const {
  const int n = kBaseDofs + static_cast<int>(perm.size());
  Eigen::MatrixXd S(n, n);
  for (int j = 0; j < n; ++j) S.col(j) = state(Eigen::VectorXd::Unit(n, j));
  return S;
}

}  // namespace hzd
