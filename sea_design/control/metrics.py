"""What a designer reads off a run: settling, torque and joint-angle error, saturation, spring range, ratings.

Control layer, called by :func:`sea_design.control.simulation.simulate` on the
recorded traces. Every figure is computed for the whole batch at once (numpy
over the batch axis); :func:`member_metrics` lays one member out as a dict.

Two torque-error bands per phase: ``steady_state_error_max`` over both ends of
each hold of the command (:func:`hold_ends`; the continuous-time band, the same
on any output grid: the design metric) and ``steady_state_error_max_logged`` at
the controller instants only, what a logger at the control rate records. The
paper's +/-0.08 N*m is read off 1 kHz logs, so a comparison with the paper
uses the logged band.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sea_design.spec.scenario import Scenario

#: Time after a phase starts (or a torque step) that the steady-state window skips, [s].
SETTLE_ALLOWANCE = 0.1
#: Window for the oscillation test at the end of a phase, [s].
OSCILLATION_WINDOW = 0.1
#: Peak-to-peak torque error at the end of a phase above which an oscillation counts, [N*m].
OSCILLATION_THRESHOLD = 0.2
#: An oscillation whose peak-to-peak falls by less than this ratio per window is sustained, not decaying.
SUSTAINED_RATIO = 0.8
#: Crossings of its mean the error must make in the window to count as an oscillation (not a lag).
OSCILLATION_CROSSINGS = 4
#: The distance from the mean that arms the crossing detector again, as a share of the peak-to-peak.
CROSSING_HYSTERESIS = 0.1
#: A spring deflection this many times the element's range (or the scenario's torque over k_s) is divergence.
DIVERGENCE_RANGE = 10.0
#: A phase that ends with the command pinned at its limit and an error above this share of the scenario's
#: torque scale has not been tracked: the run is not stable.
SATURATED_ERROR = 0.5
#: |omega_cmd| at or above this share of the velocity limit counts as saturated.
SAT_SHARE = 1 - 1e-12


def settling_time(t, e, t0, t1, band, h=None) -> float:
    """Time after t0 until |e| stays within band up to t1; inf if it never does, [s].

    ``h`` (optional) holds the error at the end of the hold that starts at each sample (see
    :func:`hold_ends`); without it e is taken as continuous (h[i] = e[i + 1]). The last hold with an end
    outside the band decides: its end outside, the error comes in with the next update; its start only,
    the crossing is interpolated linearly inside the hold, so the figure does not move by a sample period
    when the sample rate changes.

    >>> t = np.linspace(0, 1, 1001)
    >>> round(settling_time(t, 3 * np.exp(-60 * t), 0.0, 1.0, 0.15), 3)   # ln(20)/60
    0.05
    """
    e = np.atleast_2d(e)
    if h is None:
        h = np.concatenate([e[:, 1:], e[:, -1:]], axis=1)
    return float(_settling(np.asarray(t), e, np.atleast_2d(h), t0, t1, np.atleast_1d(band))[0])


def hold_ends(sig) -> np.ndarray:
    """The torque error at the end of the hold that starts at each sample, (n, samples), [N*m].

    The command tau_d is held from sample i to i + 1 while tau_s moves on, so the error jumps at each
    controller update: h[i] = tau_s[i + 1] - tau_d[i] is the plant just before the next update against the
    held command (error[i + 1] is the same instant against the new one); the last sample's is its own error.
    The metrics read both, so they see the held error's whole sawtooth on any output grid.
    """
    e = sig["error"]
    h = np.empty_like(e)
    h[:, :-1] = sig["tau_s"][:, 1:] - sig["tau_d"][:, :-1]
    h[:, -1] = e[:, -1]
    return h


def _span(t, t0, t1) -> slice:
    """The samples with t0 <= t < t1 (t ascending), as a slice."""
    return slice(int(np.searchsorted(t, t0, side="left")), int(np.searchsorted(t, t1, side="left")))


def _pairs(e, h, w: slice) -> np.ndarray:
    """e[lo], h[lo], e[lo + 1], h[lo + 1], ... over the window: both ends of each hold, (n, 2 len)."""
    return np.stack([e[:, w], h[:, w]], axis=2).reshape(e.shape[0], -1)


def _settling(t, e, h, t0, t1, band):
    w = _span(t, t0, t1)
    size = w.stop - w.start
    if size <= 0:
        return np.full(e.shape[0], math.inf)
    band = np.asarray(band)
    a, b = np.abs(e[:, w]), np.abs(h[:, w])
    out_a, out_b = ~(a <= band[:, None]), ~(b <= band[:, None])
    outside = out_a | out_b
    last = size - 1 - np.argmax(outside[:, ::-1], axis=1)
    rows = np.arange(e.shape[0])
    i = w.start + last
    tn = t[np.minimum(i + 1, t.size - 1)]
    al, bl = a[rows, last], b[rows, last]
    with np.errstate(invalid="ignore", divide="ignore"):
        inside = t[i] + (al - band) / (al - bl) * (tn - t[i]) - t0
    st = np.where(out_b[rows, last], np.where(last == size - 1, math.inf, tn - t0), inside)
    return np.where(outside.any(axis=1), st, 0.0)


def _oscillation(x):
    """Peak-to-peak of x (n, k) and how often it crosses its mean, per member.

    x is the window's error at both ends of each hold (:func:`_pairs`), so its mean is the trapezoid of the
    holds. A change of side counts only when x has been further than h = CROSSING_HYSTERESIS times the
    peak-to-peak from the mean since the last counted one (and at the window's start): the sawtooth of the
    held command near the mean is not counted twice.
    """
    if x.shape[1] == 0:
        return np.full(x.shape[0], math.inf), np.zeros(x.shape[0], int)
    ptp = np.ptp(x, axis=1)
    mean = x.mean(axis=1)
    h = CROSSING_HYSTERESIS * ptp
    side = np.signbit(x[:, 0] - mean)
    armed = np.ones(x.shape[0], bool)
    crossings = np.zeros(x.shape[0], int)
    for i in range(1, x.shape[1]):
        s = np.signbit(x[:, i] - mean)
        changed = s != side
        crossings += changed & armed
        armed = (armed & ~changed) | (np.abs(x[:, i] - mean) > h)
        side = s
    return ptp, crossings


def _phases(t, sig, scenario: Scenario, finite, torque_scale, every):
    """Per-phase arrays (n, phases): steady-state error, oscillation, joint-angle error, saturation."""
    e, n = sig["error"], sig["error"].shape[0]
    h = hold_ends(sig)
    bounds = scenario.boundaries()
    T = t[1] - t[0]
    update = np.arange(t.size) % every == 0
    sat = np.abs(sig["omega_cmd"]) >= sig["_vlim"][:, None] * SAT_SHARE
    out = {k: [] for k in ("steady_state_error_max", "steady_state_error_max_logged", "mean_error",
                           "oscillation_peak_to_peak", "oscillation_crossings", "angle_error_end",
                           "time_in_saturation", "_prev_ptp", "_pinned")}
    for t0, t1 in zip(bounds[:-1], bounds[1:]):
        w = _span(t, t0 + SETTLE_ALLOWANCE, t1)
        both = _pairs(e, h, w)
        has = both.shape[1] > 0
        logged = e[:, w][:, update[w]]
        out["steady_state_error_max"].append(np.abs(both).max(axis=1) if has else np.full(n, math.inf))
        out["steady_state_error_max_logged"].append(np.abs(logged).max(axis=1, initial=0.0) if has else np.full(n, math.inf))
        out["mean_error"].append(both.mean(axis=1) if has else np.full(n, math.inf))
        end = _span(t, t1 - OSCILLATION_WINDOW, t1)
        ptp, crossings = _oscillation(_pairs(e, h, end))
        out["oscillation_peak_to_peak"].append(ptp)
        out["oscillation_crossings"].append(crossings)
        out["_prev_ptp"].append(_oscillation(_pairs(e, h, _span(t, t1 - 2 * OSCILLATION_WINDOW,
                                                                  t1 - OSCILLATION_WINDOW)))[0])
        last = max(end.stop - 1, 0)
        last -= last % every  # the phase's last controller instant: the same on any output grid
        out["angle_error_end"].append(sig["theta_e"][:, last] - sig["theta_d"][:, last])
        out["time_in_saturation"].append(np.count_nonzero(sat[:, _span(t, t0, t1)], axis=1) * T)
        # |error| over each hold of the end window: zero where it changes sign, else the smaller end.
        ee, hh = e[:, end], h[:, end]
        smallest = np.where(ee * hh < 0.0, 0.0, np.minimum(np.abs(ee), np.abs(hh)))
        pinned = sat[:, end].all(axis=1) & (smallest.min(axis=1) > SATURATED_ERROR * torque_scale) \
            if end.stop > end.start else np.zeros(n, bool)
        out["_pinned"].append(pinned)
    arr = {k: np.column_stack(v) for k, v in out.items()}
    for k in arr:
        if arr[k].dtype.kind == "f":
            arr[k] = np.where(finite[:, None], arr[k], math.inf)
    return arr, sat


def _torque_scale(scenario: Scenario) -> float:
    return max(max(abs(p.torque_offset) for p in scenario.phase), scenario.load.gravity_torque, 1e-3)


def _torque_steps(scenario: Scenario):
    """(t0, t1, size) of every phase that changes the torque offset."""
    out, prev, b = [], 0.0, scenario.boundaries()
    for p, t0, t1 in zip(scenario.phase, b[:-1], b[1:]):
        if p.torque_offset != prev:
            out.append((t0, t1, p.torque_offset - prev))
        prev = p.torque_offset
    return out


def trace_windows(t, scenario: Scenario):
    """The sample windows the compiled metrics read: W (phases, 8), S (steps, 2), band (steps, 2).

    W per phase: the steady-state window, the end window, the one before it, the whole phase (lo, hi each);
    S per torque step: the phase's samples; band: the step's time [s] and its 5 % band [N*m].
    """
    bounds = scenario.boundaries()
    W = np.array([[x for w in (_span(t, t0 + SETTLE_ALLOWANCE, t1), _span(t, t1 - OSCILLATION_WINDOW, t1),
                               _span(t, t1 - 2 * OSCILLATION_WINDOW, t1 - OSCILLATION_WINDOW), _span(t, t0, t1))
                   for x in (w.start, w.stop)] for t0, t1 in zip(bounds[:-1], bounds[1:])], dtype=np.int64)
    steps = _torque_steps(scenario)
    S = np.array([[_span(t, t0, t1).start, _span(t, t0, t1).stop] for t0, t1, _ in steps],
                 dtype=np.int64).reshape(-1, 2)
    band = np.array([[t0, 0.05 * abs(size)] for t0, _, size in steps], dtype=float).reshape(-1, 2)
    return W, S, band


def trace_quantities(t, sig, scenario: Scenario, limits, every: int = 1) -> dict[str, Any]:
    """The raw metrics of stored traces, numpy over the batch (the reference the compiled metrics equal).

    ``every``: the controller acts on every every-th sample (``simulate``'s oversample).
    """
    e = sig["error"]
    n = e.shape[0]
    T = t[1] - t[0]
    finite_rows = np.isfinite(e)
    finite = finite_rows.all(axis=1)
    ph, sat = _phases(t, dict(sig, _vlim=limits["velocity_limit"]), scenario, finite, _torque_scale(scenario),
                      every)
    h = hold_ends(sig)
    steps = [(t0, size, np.where(finite, _settling(t, e, h, t0, t1, np.full(n, 0.05 * abs(size))), math.inf))
             for t0, t1, size in _torque_steps(scenario)]

    def peak(name):
        return np.where(finite, np.abs(sig[name]).max(axis=1), math.inf)

    beyond = np.abs(sig["theta_s"]) > limits["deflection_limit"][:, None]
    exceeded = beyond.any(axis=1) | ~finite
    return {
        "finite": finite, "first_nonfinite": np.where(finite, math.inf, t[np.argmin(finite_rows, axis=1)]),
        "phases": ph, "steps": steps,
        "peak_velocity_command": peak("omega_cmd"), "time_in_saturation": np.count_nonzero(sat, axis=1) * T,
        "peak_torque": peak("tau_s"), "peak_deflection": peak("theta_s"),
        "spring_range_exceeded_at": np.where(exceeded, t[np.argmax(beyond | ~finite_rows, axis=1)], math.inf),
        "peak_motor_velocity": peak("omega_a"), "peak_motor_torque": peak("tau_s_true"),
    }


def kernel_quantities(t, scenario: Scenario, M, PH, ST) -> dict[str, Any]:
    """The same raw metrics from the compiled kernel's rows (see :mod:`sea_design.control.trace_metrics`)."""
    from sea_design.control import trace_metrics as km

    T = t[1] - t[0]
    names = {"steady_state_error_max": km.P_SS_MAX, "steady_state_error_max_logged": km.P_SS_LOGGED,
             "mean_error": km.P_MEAN, "oscillation_peak_to_peak": km.P_PTP,
             "angle_error_end": km.P_ANGLE_END, "time_in_saturation": km.P_SAT, "_prev_ptp": km.P_PREV_PTP}
    ph = {k: PH[:, :, i].copy() for k, i in names.items()}
    ph["oscillation_crossings"] = PH[:, :, km.P_CROSSINGS].astype(np.int64)
    ph["_pinned"] = PH[:, :, km.P_PINNED] > 0.5
    return {
        "finite": M[:, km.M_FINITE] > 0.5, "first_nonfinite": M[:, km.M_FIRST_NONFINITE].copy(),
        "phases": ph, "steps": [(t0, size, ST[:, i].copy()) for i, (t0, _, size) in enumerate(_torque_steps(scenario))],
        "peak_velocity_command": M[:, km.M_PEAK_CMD].copy(), "time_in_saturation": M[:, km.M_SAT] * T,
        "peak_torque": M[:, km.M_PEAK_TAU].copy(), "peak_deflection": M[:, km.M_PEAK_DEFL].copy(),
        "spring_range_exceeded_at": M[:, km.M_EXCEEDED_AT].copy(),
        "peak_motor_velocity": M[:, km.M_PEAK_OMEGA_A].copy(), "peak_motor_torque": M[:, km.M_PEAK_TAU_TRUE].copy(),
    }


def derived_metrics(raw: dict[str, Any], scenario: Scenario, limits) -> dict[str, Any]:
    """Every metric as an array over the batch, from the raw ones; ``limits`` holds velocity_limit,
    deflection_limit, k_s and the ratings."""
    ph, finite = raw["phases"], raw["finite"]
    osc = (ph["oscillation_peak_to_peak"] > OSCILLATION_THRESHOLD) & (ph["oscillation_crossings"]
                                                                      >= OSCILLATION_CROSSINGS) & finite[:, None]
    sustained_ph = osc & (ph["oscillation_peak_to_peak"] >= SUSTAINED_RATIO * ph["_prev_ptp"])
    growing_ph = osc & (ph["oscillation_peak_to_peak"] > 1.2 * ph["_prev_ptp"])
    limit = limits["deflection_limit"]
    bound = np.where(np.isfinite(limit), DIVERGENCE_RANGE * limit,
                     DIVERGENCE_RANGE * _torque_scale(scenario) / limits["k_s"])
    return dict(
        raw, diverged_range=raw["peak_deflection"] > bound, divergence_bound=bound,
        sustained=sustained_ph.any(axis=1), growing=growing_ph.any(axis=1),
        sustained_phase=np.where(sustained_ph.any(axis=1), np.argmax(sustained_ph, axis=1), -1),
        pinned=ph["_pinned"].any(axis=1) & finite, pinned_phase=np.argmax(ph["_pinned"], axis=1),
        deflection_limit=limit, rated_speed=limits["rated_speed"], rated_torque=limits["rated_torque"])


def batch_metrics(t, sig, scenario: Scenario, limits) -> dict[str, np.ndarray]:
    """Every metric as an array over the batch, from stored traces (the numpy reference path)."""
    return derived_metrics(trace_quantities(t, sig, scenario, limits), scenario, limits)


def verdicts(a) -> tuple[np.ndarray, np.ndarray]:
    """(stable, verdict) arrays: diverged > growing / sustained oscillation > saturated > stable."""
    diverged = ~a["finite"] | a["diverged_range"]
    verdict = np.where(diverged, "diverged", np.where(a["growing"], "growing oscillation", np.where(
        a["sustained"], "sustained oscillation", np.where(a["pinned"], "saturated", "stable"))))
    return verdict == "stable", verdict


def _reason(a, j: int, scenario: Scenario, verdict: str) -> str:
    ph = a["phases"]
    if verdict == "diverged":
        if not a["finite"][j]:
            return f"non-finite state at {a['first_nonfinite'][j]:.4g} s"
        return (f"spring deflection {a['peak_deflection'][j]:.3g} rad, beyond {a['divergence_bound'][j]:.3g} rad "
                f"({DIVERGENCE_RANGE:g} times the element's range or the scenario's torque over k_s)")
    if verdict in ("growing oscillation", "sustained oscillation"):
        i = int(a["sustained_phase"][j])
        return (f"phase {scenario.phase[i].name!r}: torque error {ph['oscillation_peak_to_peak'][j, i]:.3g} N*m "
                f"peak to peak with {ph['oscillation_crossings'][j, i]} crossings in its last "
                f"{OSCILLATION_WINDOW:g} s (previous {OSCILLATION_WINDOW:g} s: {ph['_prev_ptp'][j, i]:.3g} N*m)")
    if verdict == "saturated":
        i = int(a["pinned_phase"][j])
        return (f"phase {scenario.phase[i].name!r} ends with the velocity command at its limit and a torque error "
                f"of {ph['mean_error'][j, i]:+.3g} N*m: the torque is not tracked")
    return ""


def member_metrics(a, j: int, scenario: Scenario, stable, verdict) -> dict[str, Any]:
    """The metrics of batch member j as a dict (the layout the report and the CLI read)."""
    ph, bounds = a["phases"], scenario.boundaries()
    phases = [{"name": p.name, "start": bounds[i], "end": bounds[i + 1],
               **{k: (int(ph[k][j, i]) if k == "oscillation_crossings" else float(ph[k][j, i]))
                  for k in ("steady_state_error_max", "steady_state_error_max_logged", "mean_error",
                            "oscillation_peak_to_peak",
                            "oscillation_crossings", "angle_error_end", "time_in_saturation")}}
              for i, p in enumerate(scenario.phase)]
    steps = [{"time": t0, "size": size, "settling_time_5pct": float(st[j])} for t0, size, st in a["steps"]]
    exceeded_at = float(a["spring_range_exceeded_at"][j])
    ratio_v = float(a["peak_motor_velocity"][j] / a["rated_speed"][j])
    ratio_t = float(a["peak_motor_torque"][j] / a["rated_torque"][j])
    failures = []
    if not stable[j]:
        failures.append(str(verdict[j]))
    if math.isfinite(exceeded_at):
        failures.append(f"spring deflection beyond the element's range ({a['deflection_limit'][j]:.4g} rad) "
                        f"from {exceeded_at:.4g} s, peak {a['peak_deflection'][j]:.4g} rad")
    return {
        "stable": bool(stable[j]),
        "verdict": str(verdict[j]),
        "passed": not failures,
        "failures": failures,
        "settling_time_5pct": max(s["settling_time_5pct"] for s in steps) if steps else None,
        "steady_state_error_max": max(p["steady_state_error_max"] for p in phases),
        "steady_state_error_max_logged": max(p["steady_state_error_max_logged"] for p in phases),
        "angle_error_end_max": max(abs(p["angle_error_end"]) for p in phases),
        "peak_velocity_command": float(a["peak_velocity_command"][j]),
        "time_in_saturation": float(a["time_in_saturation"][j]),
        "reason": _reason(a, j, scenario, str(verdict[j])),
        "peak_torque": float(a["peak_torque"][j]),
        "peak_deflection": float(a["peak_deflection"][j]),
        "deflection_limit": float(a["deflection_limit"][j]),
        "spring_range_exceeded": math.isfinite(exceeded_at),
        "spring_range_exceeded_at": exceeded_at if math.isfinite(exceeded_at) else None,
        "peak_motor_velocity": float(a["peak_motor_velocity"][j]),
        "motor_velocity_vs_rated": ratio_v,
        "peak_motor_torque": float(a["peak_motor_torque"][j]),
        "motor_torque_vs_rated": ratio_t,
        "steps": steps,
        "phases": phases,
    }
