"""Statistics and signal metrics of the benchmark (numpy only).

Shapes: ``(T,)`` a time series of T samples, ``(T, k)`` k channels.
"""

from __future__ import annotations

import numpy as np

Z95 = 1.959963984540054


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95 % by default).

    Returns (lo, hi); (0, 1) for n = 0.  Example: 8 / 10 -> (0.490, 0.943).
    """
    if n <= 0:
        return 0.0, 1.0
    p = successes / n
    z2 = z * z
    den = 1.0 + z2 / n
    center = (p + z2 / (2 * n)) / den
    half = z * np.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / den
    return float(max(0.0, center - half)), float(min(1.0, center + half))


def logistic_fit(x, y, ridge: float = 1e-3, iters: int = 100) -> tuple[float, float]:
    """Fit P(y = 1 | x) = 1 / (1 + exp(-(a + b x))) by Newton's method (IRLS).

    Args:
        x: (N,) covariate (e.g. impulse magnitude); y: (N,) 0/1 outcomes.
        ridge: L2 penalty on b (x standardised), keeps separable data finite.
    Returns:
        (a, b) in the units of x.
    """
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    mu, sd = x.mean(), x.std() if x.std() > 0 else 1.0
    xs = (x - mu) / sd
    X = np.stack([np.ones_like(xs), xs], 1)
    w = np.zeros(2)
    R = np.diag([0.0, ridge]) * len(x)
    for _ in range(iters):
        eta = np.clip(X @ w, -30, 30)
        pr = 1.0 / (1.0 + np.exp(-eta))
        g = X.T @ (pr - y) + R @ w
        H = (X * (pr * (1 - pr))[:, None]).T @ X + R + 1e-9 * np.eye(2)
        step = np.linalg.solve(H, g)
        w -= step
        if np.abs(step).max() < 1e-10:
            break
    b = w[1] / sd
    a = w[0] - b * mu
    return float(a), float(b)


def fifty_percent_point(x, y, bootstrap: int = 200, seed: int = 0) -> dict:
    """The x at which the logistic fit of recovery crosses 50 % (x50 = -a / b).

    Returns {"x50", "a", "b", "ci": [lo, hi] (bootstrap percentile 95 %), "note"}.
    x50 is NaN when the outcomes do not decrease with x (b >= 0) or are all equal.
    """
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    out = {"x50": float("nan"), "a": float("nan"), "b": float("nan"), "ci": [float("nan")] * 2, "note": ""}
    if len(x) < 3 or y.min() == y.max():
        out["note"] = "all outcomes equal" if len(x) >= 3 else "too few samples"
        if len(x) and y.min() == y.max():
            out["note"] += f" ({'all recovered' if y[0] else 'all fell'})"
        return out
    a, b = logistic_fit(x, y)
    out.update(a=a, b=b)
    if b >= 0:
        out["note"] = "recovery does not decrease with the magnitude"
        return out
    out["x50"] = -a / b
    rng = np.random.default_rng(seed)
    xs = []
    for _ in range(bootstrap):
        i = rng.integers(0, len(x), len(x))
        if y[i].min() == y[i].max():
            continue
        ai, bi = logistic_fit(x[i], y[i])
        if bi < 0:
            xs.append(-ai / bi)
    if len(xs) >= 10:
        out["ci"] = [float(np.percentile(xs, 2.5)), float(np.percentile(xs, 97.5))]
    return out


def rmse(a, b=None, axis=None) -> float | np.ndarray:
    """Root-mean-square of a - b (or of a) over ``axis`` (all by default), NaNs ignored."""
    d = np.asarray(a, float) - (0.0 if b is None else np.asarray(b, float))
    return np.sqrt(np.nanmean(d * d, axis=axis))


def dtw_distance(a, b, band: int | None = None) -> float:
    """Dynamic-time-warping distance between (Ta, k) and (Tb, k) sequences.

    Local cost: Euclidean distance between samples; the path cost is divided by
    the path length, so the result is a mean per-sample distance (units of the
    signal).  ``band``: Sakoe-Chiba half width in samples (None: no band).
    Computed along anti-diagonals (vectorised).
    """
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    if a.ndim == 1:
        a = a[:, None]
    if b.ndim == 1:
        b = b[:, None]
    n, m = len(a), len(b)
    C = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(-1))
    if band is not None:
        i, j = np.indices((n, m))
        C = np.where(np.abs(i * (m / n) - j) <= band, C, np.inf)
    D = np.full((n + 1, m + 1), np.inf)
    L = np.zeros((n + 1, m + 1))
    D[0, 0] = 0.0
    for s in range(2, n + m + 1):  # anti-diagonal i + j = s (1-based)
        i = np.arange(max(1, s - m), min(n, s - 1) + 1)
        j = s - i
        cand = np.stack([D[i - 1, j - 1], D[i - 1, j], D[i, j - 1]])
        lens = np.stack([L[i - 1, j - 1], L[i - 1, j], L[i, j - 1]])
        k = np.argmin(cand, 0)
        D[i, j] = C[i - 1, j - 1] + cand[k, np.arange(len(i))]
        L[i, j] = lens[k, np.arange(len(i))] + 1
    return float(D[n, m] / max(L[n, m], 1))


def sparc(speed, fs: float, fc: float = 10.0, amp_th: float = 0.05, padlevel: int = 4) -> float:
    """Spectral arc length (SPARC, Balasubramanian et al. 2015) of a speed profile (T,).

    More negative = less smooth.  ``fc``: cut-off [Hz]; ``amp_th``: amplitude
    threshold of the adaptive cut-off.
    """
    v = np.asarray(speed, float)
    if len(v) < 4 or not np.all(np.isfinite(v)):
        return float("nan")
    nfft = int(2 ** (np.ceil(np.log2(len(v))) + padlevel))
    f = np.arange(0, fs, fs / nfft)
    Mf = np.abs(np.fft.fft(v, nfft))
    if Mf.max() <= 0:
        return float("nan")
    Mf = Mf / Mf.max()
    sel = f <= fc
    f, Mf = f[sel], Mf[sel]
    idx = np.nonzero(Mf >= amp_th)[0]
    f, Mf = f[idx[0] : idx[-1] + 1], Mf[idx[0] : idx[-1] + 1]
    df = np.diff(f) / (f[-1] - f[0]) if f[-1] > f[0] else np.zeros(len(f) - 1)
    return float(-np.sum(np.sqrt(df**2 + np.diff(Mf) ** 2)))


def log_dimensionless_jerk(vel, fs: float) -> float:
    """Log dimensionless jerk (LDLJ) of a velocity record (T,) or (T, k) (mean over channels).

    LDLJ = -ln( (T^3 / v_peak^2) int |d^2 v / dt^2|^2 dt ); more negative = less smooth.
    """
    v = np.asarray(vel, float)
    if v.ndim == 1:
        v = v[:, None]
    if len(v) < 5:
        return float("nan")
    dt = 1.0 / fs
    T = (len(v) - 1) * dt
    jerk = np.gradient(np.gradient(v, dt, axis=0), dt, axis=0)
    vals = []
    for c in range(v.shape[1]):
        vp = np.abs(v[:, c]).max()
        if vp <= 1e-9:
            continue
        vals.append(-np.log(T**3 / vp**2 * np.sum(jerk[:, c] ** 2) * dt))
    return float(np.mean(vals)) if vals else float("nan")


def high_frequency_share(x, fs: float, f_lo: float = 10.0) -> float:
    """Share of the power of a record (T,) or (T, k) at frequencies >= ``f_lo`` [Hz], in [0, 1].

    Each channel's mean is removed; the power spectra (Hann window) of all channels are
    summed, so strong channels count more.  Walking moves joints below about 6 Hz; a
    policy whose targets alternate between control steps puts its power near fs / 2.
    NaN for a record shorter than 8 samples or without power.
    """
    v = np.asarray(x, float)
    if v.ndim == 1:
        v = v[:, None]
    if len(v) < 8:
        return float("nan")
    v = (v - v.mean(axis=0)) * np.hanning(len(v))[:, None]
    p = np.sum(np.abs(np.fft.rfft(v, axis=0)) ** 2, axis=1)
    p[1 : len(v) - len(v) // 2] *= 2.0  # one-sided: the negative frequencies, except DC and Nyquist
    f = np.fft.rfftfreq(len(v), 1.0 / fs)
    total = float(p[1:].sum())
    return float(p[f >= f_lo].sum() / total) if total > 0 else float("nan")


def step_response(t, v, t_step: float, target: float, settle_window: float = 3.0) -> dict:
    """Rise time, steady-state error and oscillation amplitude of a step response.

    Args:
        t: (T,) times [s]; v: (T,) response; t_step: time of the command step;
        target: commanded value after the step (from 0 before it);
        settle_window: the last ``settle_window`` seconds are the steady state.
    Returns:
        {"rise_time": first time (after t_step) v reaches 90 % of target minus
        the first time it reaches 10 % (NaN if never), "steady_state_error":
        target - mean(v) over the window, "oscillation_amplitude": half the
        5-95 % percentile range of v over the window, "steady_state_mean"}.
    """
    t = np.asarray(t, float)
    v = np.asarray(v, float)
    after = t >= t_step
    ta, va = t[after], v[after]

    def first(level):
        idx = np.nonzero(va >= level)[0]
        return ta[idx[0]] if len(idx) else np.nan

    t10, t90 = first(0.1 * target), first(0.9 * target)
    win = t >= t[-1] - settle_window
    vw = v[win]
    return {
        "rise_time": float(t90 - t10) if np.isfinite(t90) and np.isfinite(t10) else float("nan"),
        "t90": float(t90 - t_step) if np.isfinite(t90) else float("nan"),
        "steady_state_mean": float(vw.mean()),
        "steady_state_error": float(target - vw.mean()),
        "oscillation_amplitude": float(0.5 * (np.percentile(vw, 95) - np.percentile(vw, 5))),
    }


def moving_average(x, k: int) -> np.ndarray:
    """Trailing moving average of (T,) over k samples (first k-1 values average what there is)."""
    x = np.asarray(x, float)
    c = np.cumsum(np.insert(x, 0, 0.0))
    out = np.empty_like(x)
    idx = np.arange(len(x))
    lo = np.maximum(0, idx - k + 1)
    out[:] = (c[idx + 1] - c[lo]) / (idx + 1 - lo)
    return out


def sustained_max(t, x, hold: float) -> float:
    """The highest level L such that x(t) >= L for a continuous ``hold`` seconds: max over
    windows of length ``hold`` of the window minimum (NaN if the record is shorter)."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if len(t) < 2 or t[-1] - t[0] < hold:
        return float("nan")
    dt = np.median(np.diff(t))
    k = max(1, int(round(hold / dt)))
    if len(x) < k:
        return float("nan")
    from numpy.lib.stride_tricks import sliding_window_view

    return float(sliding_window_view(x, k).min(axis=1).max())


def fundamental_phase(x, fs: float, f0: float) -> tuple[float, float]:
    """(phase [rad], amplitude) of the component of (T,) at frequency f0 [Hz] (mean removed)."""
    x = np.asarray(x, float) - np.mean(x)
    t = np.arange(len(x)) / fs
    z = np.sum(x * np.exp(-2j * np.pi * f0 * t)) * 2 / len(x)
    return float(np.angle(z)), float(np.abs(z))


def wrap_angle(a):
    """Wrap angles to (-pi, pi]."""
    return (np.asarray(a, float) + np.pi) % (2 * np.pi) - np.pi
