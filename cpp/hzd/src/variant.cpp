// The typed NLP variant: its text form (stored in gait files) and the warm-start policy.
#include "hzd/variant.hpp"

#include "hzd/robot_model.hpp"

namespace hzd {

std::string toString(StartKind k) {
  static const char* names[kStartKinds] = {"cold", "resolve", "new-command",
                                           "lifted", "slower", "retry"};
  return names[static_cast<int>(k)];
}

std::string Variant::str() const {
  if (!valid()) return "";
  std::string s = domains == 2 ? "2d-" : "1d-";
  if (phase == PhaseKind::Time) return s + "time";
  return s + (direction < 0 ? "state-" : "state+");
}

Variant Variant::parse(const std::string& text) {
  Variant v;
  if (text.empty()) return v;
  const bool one = text.compare(0, 3, "1d-") == 0, two = text.compare(0, 3, "2d-") == 0;
  const std::string phase = text.size() > 3 ? text.substr(3) : "";
  if ((one || two) && (phase == "time" || phase == "state+" || phase == "state-")) {
    v.domains = two ? 2 : 1;
    v.phase = phase == "time" ? PhaseKind::Time : PhaseKind::State;
    v.direction = phase == "time" ? 0 : phase == "state+" ? 1 : -1;
    return v;
  }
  throw ModelError("invalid variant '" + text +
                   "': expected 1d- or 2d- followed by time, state+ or state-");
}

bool Variant::liftsFrom(const Variant& from) const {
  return valid() && from.valid() && domains == 2 && from.domains == 1 && phase == from.phase &&
         direction == from.direction;
}

bool Variant::canWarm(const Variant& from) const {
  return (valid() && *this == from) || liftsFrom(from);
}

std::string Variant::functionName(const std::string& prefix) const {
  std::string s = prefix + "_" + (domains == 2 ? "2d_" : "1d_");
  if (phase == PhaseKind::Time) return s + "time";
  return s + (direction < 0 ? "state_bwd" : "state_fwd");
}

}  // namespace hzd
