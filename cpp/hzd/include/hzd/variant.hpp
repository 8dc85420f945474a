// gaitopt HZD core: which NLP a command uses (the variant) and how a solve starts.
//
// The variant of a command is a typed value: one step (mirrored) or two domains, the time
// or the state phase and, for the state phase, the direction of the hip progression. Its
// text form ("1d-time", "2d-state+", "1d-state-") is what gait files store; parse() reads
// it, str() writes it.
#pragma once

#include <string>

namespace hzd {

/// The phase variable of the virtual constraints: normalised time, or the hip progression.
enum class PhaseKind { Time, State };

/// How a solve starts; each kind has its own Ipopt instance per variant (their options
/// differ). Cold: from a guess. Resolve: warm at the warm point's own command. NewCommand:
/// warm at another command. Lifted: from a lifted one-step point (GaitProblem::
/// twoDomainStart). Slower: warm at a slower command when GaitOptions::warm_mu_init_slower
/// > 0 (its own initial mu). Retry: a warm start that the stall guard stopped, again from
/// its warm point (GaitOptions::warm_retry_mu_init).
enum class StartKind { Cold, Resolve, NewCommand, Lifted, Slower, Retry };
constexpr int kStartKinds = 6;

/// "cold", "resolve", "new-command", "lifted", "slower", "retry".
std::string toString(StartKind k);

/// One NLP variant of the gait problem. Default-constructed: no variant (domains 0, text
/// "", as a GaitResult that no solve made).
struct Variant {
  int domains = 0;                  ///< 1: one step solved, the second mirrored; 2: both
  PhaseKind phase = PhaseKind::Time;
  /// State phase: +1 where the hip progresses forward (vx >= 0), -1 backward; 0 for time.
  int direction = 0;

  bool valid() const { return domains > 0; }
  bool twoDomain() const { return domains == 2; }
  bool statePhase() const { return phase == PhaseKind::State; }

  /// "1d-time", "2d-state+", "1d-state-", ... (the form gait files store).
  std::string str() const;
  /// The variant of a stored text form ("" is no variant); throws ModelError on anything else.
  static Variant parse(const std::string& text);

  /// The same variant with `d` domains (the two-domain variant a one-step gait lifts to).
  Variant withDomains(int d) const {
    Variant v = *this;
    v.domains = d;
    return v;
  }

  /// Whether a result of variant `from` gives this variant a primal-dual warm start: the
  /// same variant, or a one-step variant of the same phase and direction (through its
  /// lift to two domains, GaitProblem::twoDomainStart) when this one has two domains.
  bool canWarm(const Variant& from) const;
  /// Whether a result of `from` reaches this variant through a lift (the second case above).
  bool liftsFrom(const Variant& from) const;

  /// A CasADi-valid function name: prefix + "_" + "2d_state_fwd" ("1d_time", "1d_state_bwd").
  std::string functionName(const std::string& prefix) const;

  bool operator==(const Variant& o) const {
    return domains == o.domains && phase == o.phase && direction == o.direction;
  }
  bool operator!=(const Variant& o) const { return !(*this == o); }
  bool operator<(const Variant& o) const { return str() < o.str(); }
};

}  // namespace hzd
