"""Automatic reward balancing: keep imitation and velocity tracking about equal.

The paper's gait 2 was found by hand: "We iteratively adjusted the weights of
the positive rewards so that their average values were approximately the same
for each episode".  :class:`RewardBalancer` does this during training from the
per-episode means the environment logs (``episode/<term>``, already weighted).
The rule is in :class:`rl.config.BalanceConfig`.
"""

from __future__ import annotations

import math

from rl.config import BalanceConfig
from rl.rewards import IMITATION_TERMS, TRACKING_TERMS


class RewardBalancer:
    """Adapts the positive imitation and tracking weights; state is saved with checkpoints."""

    def __init__(self, cfg: BalanceConfig, base_weights: dict[str, float]) -> None:
        self.cfg = cfg
        self.base = dict(base_weights)
        self.imitation = [k for k in IMITATION_TERMS if self.base.get(k, 0.0) > 0]
        self.tracking = [k for k in TRACKING_TERMS if k in cfg.tracking and self.base.get(k, 0.0) > 0]
        self.active = bool(cfg.enabled and self.imitation and self.tracking)
        self.scale_imitation = 1.0
        self.scale_tracking = 1.0
        self.mean_imitation: float | None = None
        self.mean_tracking: float | None = None
        self._acc = [0.0, 0.0, 0]  # sums of group means weighted by episode counts, count

    def observe(self, log: dict) -> None:
        """Accumulate the group means of the episodes that ended in one env step."""
        n = int(log.get("episode/num_done", 0))
        if not self.active or n == 0:
            return
        self._acc[0] += n * sum(log.get(f"episode/{k}", 0.0) for k in self.imitation)
        self._acc[1] += n * sum(log.get(f"episode/{k}", 0.0) for k in self.tracking)
        self._acc[2] += n

    def weights(self) -> dict[str, float]:
        """Current weights: the base weights with the group scales applied."""
        w = dict(self.base)
        for k in self.imitation:
            w[k] = self.base[k] * self.scale_imitation
        for k in self.tracking:
            w[k] = self.base[k] * self.scale_tracking
        return w

    def update(self, iteration: int, command_level: float = 1.0) -> bool:
        """Every ``interval`` iterations adapt the scales; returns True if the weights changed.

        ``command_level``: the command curriculum's level in [0, 1].  Below 1, with
        ``cfg.after_curriculum``, the scales are held at 1 (the preset's weights) and the
        episodes seen so far are forgotten.
        """
        if not self.active:
            return False
        if self.cfg.after_curriculum and command_level < 1.0:
            self._acc = [0.0, 0.0, 0]
            self.mean_imitation = self.mean_tracking = None
            changed = (self.scale_imitation, self.scale_tracking) != (1.0, 1.0)
            self.scale_imitation = self.scale_tracking = 1.0
            return changed
        if (iteration + 1) % self.cfg.interval != 0 or self._acc[2] == 0:
            return False
        imit, track = self._acc[0] / self._acc[2], self._acc[1] / self._acc[2]
        self._acc = [0.0, 0.0, 0]
        a = self.cfg.smoothing
        self.mean_imitation = imit if self.mean_imitation is None else a * self.mean_imitation + (1 - a) * imit
        self.mean_tracking = track if self.mean_tracking is None else a * self.mean_tracking + (1 - a) * track
        if self.mean_imitation <= 0 or self.mean_tracking <= 0:
            return False
        ratio = self.mean_imitation / self.mean_tracking
        f = math.exp(0.5 * self.cfg.rate * math.log(ratio))
        lo, hi = self.cfg.min_scale, self.cfg.max_scale
        old_i, old_t = self.scale_imitation, self.scale_tracking
        self.scale_imitation = min(max(old_i / f, lo), hi)
        self.scale_tracking = min(max(old_t * f, lo), hi)
        # the group means were measured with the old weights: rescale them to the new ones
        self.mean_imitation *= self.scale_imitation / old_i
        self.mean_tracking *= self.scale_tracking / old_t
        return True

    def state_dict(self) -> dict:
        return {
            "scale_imitation": self.scale_imitation,
            "scale_tracking": self.scale_tracking,
            "mean_imitation": -1.0 if self.mean_imitation is None else self.mean_imitation,
            "mean_tracking": -1.0 if self.mean_tracking is None else self.mean_tracking,
            "tracking": list(self.tracking),
        }

    def load_state_dict(self, state: dict) -> None:
        self.scale_imitation = float(state["scale_imitation"])
        self.scale_tracking = float(state["scale_tracking"])
        mi, mt = float(state["mean_imitation"]), float(state["mean_tracking"])
        self.mean_imitation = None if mi < 0 else mi
        self.mean_tracking = None if mt < 0 else mt
        if list(state.get("tracking", TRACKING_TERMS)) != self.tracking:
            # a run resumed with another tracking group: its mean was of other terms; the scales go on
            self.mean_imitation = self.mean_tracking = None
