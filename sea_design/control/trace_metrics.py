"""One member's metrics read off its trace inside the compiled kernel, while the trace is still in cache.

Control layer, called by the sample loop (:mod:`sea_design.control.loop`) after each member's run. The
definitions are those of :func:`sea_design.control.metrics.trace_quantities` (the numpy reference over
a batch of stored traces, tests/test_control_integration.py compares the two); the windows come from
:func:`sea_design.control.metrics.trace_windows`. A large batch never stores its traces: each thread
reuses one member-sized scratch trace.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# Rows of the trace (the order of loop.SIGNALS).
THETA_E, THETA_D, TAU_S, TAU_D, TAU_S_TRUE, ERROR, OMEGA_CMD, OMEGA_HAT, THETA_S, TAU_CONTACT, OMEGA_A = range(11)
# Member row: finite, first non-finite time, peaks, saturated samples, spring range exceeded at.
(M_FINITE, M_FIRST_NONFINITE, M_PEAK_CMD, M_PEAK_TAU, M_PEAK_DEFL, M_PEAK_OMEGA_A, M_PEAK_TAU_TRUE, M_SAT,
 M_EXCEEDED_AT, N_MEMBER) = range(10)
# Phase row.
(P_SS_MAX, P_MEAN, P_PTP, P_CROSSINGS, P_PREV_PTP, P_ANGLE_END, P_SAT, P_PINNED, P_SS_LOGGED, N_PHASE) = range(10)
# Window columns (lo, hi sample indices): steady-state window, end window, the window before it, the phase.
W_SS, W_END, W_PREV, W_PHASE = 0, 2, 4, 6
#: |omega_cmd| at or above this share of the limit counts as saturated (as in metrics.py).
SAT_SHARE = 1 - 1e-12
#: The distance from the mean that arms the crossing detector again, a share of the peak-to-peak (as in metrics.py).
CROSSING_HYSTERESIS = 0.1


@njit(cache=True, error_model="numpy")
def hold_ends(rec, h):
    """h[i]: the torque error at the end of the hold that starts at sample i, [N*m]; h filled in place.

    The command tau_d is held from sample i to sample i + 1 while tau_s moves on, so the error jumps at
    every controller update: h[i] = tau_s[i + 1] - tau_d[i] is the plant just before the next sample against
    the held command, rec[ERROR, i + 1] the same instant against the new one. Between two updates (a finer
    output grid) the two are equal. The run's last sample has no end: h = its own error.
    """
    steps = h.shape[0]
    for i in range(steps - 1):
        h[i] = rec[TAU_S, i + 1] - rec[TAU_D, i]
    h[steps - 1] = rec[ERROR, steps - 1]


@njit(cache=True, error_model="numpy", inline="always")
def _crossing(v, mean, thr, side, armed, crossings):
    """One value of the crossing detector: (side, armed, crossings) after v."""
    s = np.signbit(v - mean)
    if s != side:
        if armed:
            crossings += 1
        armed = False
    if abs(v - mean) > thr:
        armed = True
    return s, armed, crossings


@njit(cache=True, error_model="numpy")
def _oscillation(e, h, lo, hi):
    """Peak-to-peak of the error over samples lo..hi (both ends of each hold) and its mean crossings.

    The sequence is e[lo], h[lo], e[lo + 1], h[lo + 1], ...; its mean is the trapezoid of each hold, a
    crossing counts with the dead band of metrics._oscillation.
    """
    if hi <= lo:
        return math.inf, 0
    mean = 0.0
    top, bottom = -math.inf, math.inf
    for i in range(lo, hi):
        mean += e[i] + h[i]
        top = max(top, e[i], h[i])
        bottom = min(bottom, e[i], h[i])
    mean /= 2 * (hi - lo)
    thr = CROSSING_HYSTERESIS * (top - bottom)
    crossings = 0
    side = np.signbit(e[lo] - mean)
    armed = True
    side, armed, crossings = _crossing(h[lo], mean, thr, side, armed, crossings)
    for i in range(lo + 1, hi):
        side, armed, crossings = _crossing(e[i], mean, thr, side, armed, crossings)
        side, armed, crossings = _crossing(h[i], mean, thr, side, armed, crossings)
    return top - bottom, crossings


@njit(cache=True, error_model="numpy")
def _settling(t, e, h, lo, hi, t0, band):
    """Time after t0 until |error| stays within band up to sample hi, both ends of each hold seen; inf if never, [s].

    The last hold with an end outside the band decides: its end outside, the error comes in with the next
    update (at t[i + 1]); its start only, the crossing is interpolated inside the hold.
    """
    if hi <= lo:
        return math.inf
    last = -1
    for i in range(hi - 1, lo - 1, -1):
        if not (abs(e[i]) <= band and abs(h[i]) <= band):
            last = i
            break
    if last < 0:
        return 0.0
    a, b = abs(e[last]), abs(h[last])
    nxt = min(last + 1, t.shape[0] - 1)
    if not b <= band:
        return math.inf if last == hi - 1 else t[nxt] - t0
    return t[last] + (a - band) / (a - b) * (t[nxt] - t[last]) - t0


@njit(cache=True, error_model="numpy")
def _member(rec, t, vlim, dlim, M):
    """Finite, peaks, saturated samples and the spring range of one trace; M filled in place."""
    steps = t.shape[0]
    e = rec[ERROR]
    first = -1
    exceeded = -1
    sat = 0
    peaks = np.zeros(5)
    rows = (OMEGA_CMD, TAU_S, THETA_S, OMEGA_A, TAU_S_TRUE)
    for i in range(steps):
        if first < 0 and not math.isfinite(e[i]):
            first = i
        if exceeded < 0 and (abs(rec[THETA_S, i]) > dlim or not math.isfinite(e[i])):
            exceeded = i
        if abs(rec[OMEGA_CMD, i]) >= vlim * SAT_SHARE:
            sat += 1
        for k in range(5):
            peaks[k] = max(peaks[k], abs(rec[rows[k], i]))
    finite = first < 0
    M[M_FINITE] = 1.0 if finite else 0.0
    M[M_FIRST_NONFINITE] = math.inf if finite else t[first]
    for k in range(5):
        M[M_PEAK_CMD + k] = peaks[k] if finite else math.inf
    M[M_SAT] = sat
    M[M_EXCEEDED_AT] = math.inf if exceeded < 0 else t[exceeded]
    return finite


@njit(cache=True, error_model="numpy")
def _steady(e, h, lo, hi, every, out):
    """The steady-state window's band (both ends of each hold), logged band (controller instants), mean."""
    top, logged, total = 0.0, 0.0, 0.0
    for i in range(lo, hi):
        top = max(top, abs(e[i]), abs(h[i]))
        total += e[i] + h[i]
    for i in range(lo + (-lo) % every, hi, every):  # the controller instants
        logged = max(logged, abs(e[i]))
    out[P_SS_MAX] = top if hi > lo else math.inf
    out[P_SS_LOGGED] = logged if hi > lo else math.inf
    out[P_MEAN] = total / (2 * (hi - lo)) if hi > lo else math.inf


@njit(cache=True, error_model="numpy")
def _phase(rec, h, W, vlim, pin_error, T, every, finite, out):
    """One phase's row (steady state, oscillation, joint-angle error, saturation, pinned) in place."""
    e = rec[ERROR]
    _steady(e, h, W[W_SS], W[W_SS + 1], every, out)
    lo, hi = W[W_END], W[W_END + 1]
    out[P_PTP], crossings = _oscillation(e, h, lo, hi)
    out[P_CROSSINGS] = crossings
    out[P_PREV_PTP] = _oscillation(e, h, W[W_PREV], W[W_PREV + 1])[0]
    last = max(hi - 1, 0)
    last -= last % every  # the phase's last controller instant: the same on any output grid
    out[P_ANGLE_END] = rec[THETA_E, last] - rec[THETA_D, last]
    sat = 0
    for i in range(W[W_PHASE], W[W_PHASE + 1]):
        if abs(rec[OMEGA_CMD, i]) >= vlim * SAT_SHARE:
            sat += 1
    out[P_SAT] = sat * T
    pinned = hi > lo
    smallest = math.inf
    for i in range(lo, hi):
        pinned = pinned and abs(rec[OMEGA_CMD, i]) >= vlim * SAT_SHARE
        # |error| over the hold: zero where it changes sign, else the smaller end.
        smallest = min(smallest, 0.0 if e[i] * h[i] < 0.0 else min(abs(e[i]), abs(h[i])))
    out[P_PINNED] = 1.0 if (pinned and smallest > pin_error and finite) else 0.0
    if not finite:
        for k in (P_SS_MAX, P_SS_LOGGED, P_MEAN, P_PTP, P_PREV_PTP, P_ANGLE_END, P_SAT):
            out[k] = math.inf


@njit(cache=True, error_model="numpy")
def trace_metrics(rec, t, W, S, band, vlim, dlim, pin_error, every, M, PH, ST):
    """Every raw metric of one member's trace rec (len(SIGNALS), samples) into M, PH (phases, N_PHASE), ST.

    W (phases, 8) and S (steps, 2) are sample windows; band (steps, 2) holds each torque step's time [s]
    and its settling band [N*m]; the controller acts on every ``every``-th sample.
    """
    finite = _member(rec, t, vlim, dlim, M)
    T = t[1] - t[0]
    h = np.empty(t.shape[0])
    hold_ends(rec, h)
    for p in range(W.shape[0]):
        _phase(rec, h, W[p], vlim, pin_error, T, every, finite, PH[p])
    e = rec[ERROR]
    for s in range(S.shape[0]):
        lo, hi = S[s, 0], S[s, 1]
        ST[s] = _settling(t, e, h, lo, hi, band[s, 0], band[s, 1]) if finite else math.inf
