"""Compiled kernels of the batched calculators (calc/batch.py): loops over designs that numpy cannot express.

Calculators layer, below calc/batch.py. Each kernel runs one design per iteration (numba ``prange``) on
plain arrays and gives what the scalar calculator gives for that design: the polygon clearances of
calc/layout.py (``layout.encoder_room``, ``layout.slider_posts``), the same segment distances and
inside tests as :func:`sea_design.calc.layout.polygon_distance`, in the same order of pairs. The
scalar functions stay the readable reference (tests/test_batch.py compares with ``evaluate``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(cache=True, inline="always")
def _point_seg(px, py, ax, ay, bx, by):
    abx, aby = bx - ax, by - ay
    t = ((px - ax) * abx + (py - ay) * aby) / max(abx * abx + aby * aby, 1e-300)
    t = min(max(t, 0.0), 1.0)
    dx, dy = px - (ax + t * abx), py - (ay + t * aby)
    return math.sqrt(dx * dx + dy * dy)


@njit(cache=True, inline="always")
def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit(cache=True)
def segment_distance_scalar(p1x, p1y, p2x, p2y, q1x, q1y, q2x, q2y):
    """spring_element.segment_distance for one pair of segments, [m]."""
    if (_orient(p1x, p1y, p2x, p2y, q1x, q1y) * _orient(p1x, p1y, p2x, p2y, q2x, q2y) < 0
            and _orient(q1x, q1y, q2x, q2y, p1x, p1y) * _orient(q1x, q1y, q2x, q2y, p2x, p2y) < 0):
        return 0.0
    return min(min(_point_seg(p1x, p1y, q1x, q1y, q2x, q2y), _point_seg(p2x, p2y, q1x, q1y, q2x, q2y)),
               min(_point_seg(q1x, q1y, p1x, p1y, p2x, p2y), _point_seg(q2x, q2y, p1x, p1y, p2x, p2y)))


@njit(cache=True)
def _inside(px, py, poly):
    """layout.polygon_distance's inside test: every edge cross product >= 0, or every one <= 0."""
    n = poly.shape[0]
    pos, neg = True, True
    for e in range(n):
        ax, ay = poly[e, 0], poly[e, 1]
        bx, by = poly[(e + 1) % n, 0], poly[(e + 1) % n, 1]
        d = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
        pos = pos and d >= 0
        neg = neg and d <= 0
    return pos or neg


@njit(cache=True)
def _circle(P):
    """Centre (the corners' mean) and radius of a circle holding every corner of P: (cx, cy, r)."""
    n = P.shape[0]
    cx, cy = 0.0, 0.0
    for i in range(n):
        cx += P[i, 0]
        cy += P[i, 1]
    cx, cy = cx / n, cy / n
    r2 = 0.0
    for i in range(n):
        dx, dy = P[i, 0] - cx, P[i, 1] - cy
        r2 = max(r2, dx * dx + dy * dy)
    return cx, cy, math.sqrt(r2) * (1 + 1e-12)  # a hair wider: the bound must hold through rounding


@njit(cache=True, inline="always")
def _point_seg2(px, py, ax, ay, abx, aby, ab2):
    """Squared distance of a point to a segment (a, a + ab), |ab|^2 given: _point_seg's value squared."""
    t = min(max(((px - ax) * abx + (py - ay) * aby) / max(ab2, 1e-300), 0.0), 1.0)
    dx, dy = px - (ax + t * abx), py - (ay + t * aby)
    return dx * dx + dy * dy


@njit(cache=True, inline="always")
def _corners_to_edges2(A, B, nb):
    """The smallest squared distance of a corner of A to one of B's first nb edges."""
    NB = B.shape[0]
    best = math.inf
    for e in range(nb):
        ax, ay = B[e, 0], B[e, 1]
        abx, aby = B[(e + 1) % NB, 0] - ax, B[(e + 1) % NB, 1] - ay
        ab2 = abx * abx + aby * aby
        for i in range(A.shape[0]):
            best = min(best, _point_seg2(A[i, 0], A[i, 1], ax, ay, abx, aby, ab2))
    return best


@njit(cache=True)
def _crossing_or_nearest2(P, Q, n, m):
    """0 if one of P's first n edges properly crosses one of Q's first m edges, else the smallest squared
    distance of a corner of either to an edge of the other: segment_distance over every edge pair, with
    each point-to-edge distance computed once (the same numbers in fewer operations; no scratch arrays)."""
    N, M = P.shape[0], Q.shape[0]
    for i in range(n):
        ax, ay, bx, by = P[i, 0], P[i, 1], P[(i + 1) % N, 0], P[(i + 1) % N, 1]
        for j in range(m):
            cx, cy, dx, dy = Q[j, 0], Q[j, 1], Q[(j + 1) % M, 0], Q[(j + 1) % M, 1]
            if (_orient(ax, ay, bx, by, cx, cy) * _orient(ax, ay, bx, by, dx, dy) < 0
                    and _orient(cx, cy, dx, dy, ax, ay) * _orient(cx, cy, dx, dy, bx, by) < 0):
                return 0.0
    return min(_corners_to_edges2(Q, P, n), _corners_to_edges2(P, Q, m))



@njit(cache=True)
def polygon_distance_scalar(P, Q, skip_above):
    """layout.polygon_distance of two convex polygons (a segment is a polygon of two corners); returns inf
    without computing it where the circles around the two put the distance at or above ``skip_above`` (a
    running minimum cannot come from it)."""
    if skip_above < math.inf:
        px, py, pr = _circle(P)
        qx, qy, qr = _circle(Q)
        if math.hypot(px - qx, py - qy) - pr - qr >= skip_above * (1 + 1e-9) + 1e-12:
            return math.inf
    if _inside(P[0, 0], P[0, 1], Q) or _inside(Q[0, 0], Q[0, 1], P):
        return 0.0
    n, m = P.shape[0], Q.shape[0]
    # a segment's two edges are the same segment: one edge each
    return math.sqrt(_crossing_or_nearest2(P, Q, n if n > 2 else 1, m if m > 2 else 1))


@njit(cache=True)
def _circles(polys):
    """:func:`_circle` of each polygon of a sequence (C, corners, 2): (C, 3), computed once per body."""
    out = np.empty((polys.shape[0], 3))
    for c in range(polys.shape[0]):
        out[c, 0], out[c, 1], out[c, 2] = _circle(polys[c])
    return out


@njit(cache=True)
def _nearest_first(polys, circ, offset, Q, qc, lower, step, scale, cap):
    """The smallest of polygon_distance(polys[c], Q) - offset over a sequence of polygons c (a body at the
    scan's angles), exact where it is below ``cap`` (a running minimum the caller already has; inf where no
    polygon can beat it): the one nearest by its corner circle first, then in order each whose lower bound
    can still beat the best so far. Two bounds: the corner circles' gap (``circ``: :func:`_circles` of polys,
    ``qc``: Q's circle), and the last distance computed less how far the corners have moved since
    (``scale * step[c]``: the most any corner moves from c - 1 to c; the distance of two sets changes by no
    more than that). ``lower`` is scratch space of len(polys) at least."""
    C = polys.shape[0]
    first = 0
    for c in range(C):
        lower[c] = math.sqrt((circ[c, 0] - qc[0]) ** 2 + (circ[c, 1] - qc[1]) ** 2) - circ[c, 2] - qc[2] - offset
        if lower[c] < lower[first]:
            first = c
    if lower[first] >= cap * (1 + 1e-9) + 1e-12:  # not one of them can come nearer than the running minimum
        return math.inf
    best = polygon_distance_scalar(polys[first], Q, math.inf) - offset
    last, moved = -math.inf, 0.0
    for c in range(C):
        moved += scale * step[c]
        if c == first:
            last, moved = best, 0.0
            continue
        if max(lower[c], last - moved) < min(best, cap) * (1 + 1e-9) + 1e-12:
            last, moved = polygon_distance_scalar(polys[c], Q, math.inf) - offset, 0.0
            best = min(best, last)
    return best


@njit(cache=True)
def _layout_polygons(G, S0, theta, phi, r_in, r_out, half_w):
    """One design's springs as segments (n * K, 2, 2), ground seat to slider seat at the K angles, and its
    sliders' boxes (s, K, 4, 2) from r_in to r_out (layout.slider_box)."""
    n, K, s = G.shape[0], theta.shape[0], phi.shape[0]
    segs = np.empty((n * K, 2, 2))
    boxes = np.empty((s, K, 4, 2))
    cphi, sphi = np.cos(phi), np.sin(phi)
    for k in range(K):
        c, sn = math.cos(theta[k]), math.sin(theta[k])
        for i in range(n):
            segs[i * K + k, 0, 0], segs[i * K + k, 0, 1] = G[i, 0], G[i, 1]
            segs[i * K + k, 1, 0] = S0[i, 0] * c - S0[i, 1] * sn
            segs[i * K + k, 1, 1] = S0[i, 0] * sn + S0[i, 1] * c
        for j in range(s):  # the direction phi_j + theta_k by the angle-sum identities (no more trigonometry)
            ex, ey = cphi[j] * c - sphi[j] * sn, sphi[j] * c + cphi[j] * sn
            tx, ty = -ey, ex
            for q, (r, w) in enumerate(((r_in, -half_w), (r_out, -half_w), (r_out, half_w), (r_in, half_w))):
                boxes[j, k, q, 0], boxes[j, k, q, 1] = r * ex + w * tx, r * ey + w * ty
    return segs, boxes


@njit(cache=True, parallel=True)
def encoder_room_kernel(posts, box, G, S0, theta, phi, slider_of, r_in, r_out, half_w, half_od, valid):
    """layout.encoder_room and layout.slider_posts of N designs with the same slider count.

    posts (N, n, 4, 2): seat-post corners; box (N, 4, 2): the encoder module's footprint; G, S0 (N, n, 2): the
    springs' ground and slider seats at rest; theta (N, K): the angles; phi (s,): the sliders' angles at rest;
    slider_of (n,); r_in, r_out, half_w: the slider boxes' radial extent and half width; half_od (N,).
    Returns (encoder gap, slider-to-post gap), [m]: NaN where the layout is invalid, the second inf where no
    slider faces another's post (one slider).
    """
    N, n, s, K = posts.shape[0], posts.shape[1], phi.shape[0], theta.shape[1]
    enc = np.empty(N)
    post = np.empty(N)
    for d in prange(N):
        if not valid[d]:
            enc[d], post[d] = np.nan, np.nan
            continue
        segs, boxes = _layout_polygons(G[d], S0[d], theta[d], phi, r_in[d], r_out[d], half_w[d])
        lower = np.empty(K)
        turn = np.empty(K)  # chord of a unit radius from angle k - 1 to k
        turn[0] = 0.0
        for k in range(1, K):
            turn[k] = 2 * math.sin(abs(theta[d, k] - theta[d, k - 1]) / 2)
        # the encoder module against every seat post, spring (a segment, less half its coil) and slider
        qc = np.empty(3)
        qc[0], qc[1], qc[2] = _circle(box[d])
        best = math.inf
        for i in range(n):
            best = min(best, polygon_distance_scalar(posts[d, i], box[d], best))
            body = segs[i * K:(i + 1) * K]
            best = min(best, _nearest_first(body, _circles(body), half_od[d], box[d], qc, lower, turn,
                                            math.hypot(S0[d, i, 0], S0[d, i, 1]), best))
        reach = math.hypot(r_out[d], half_w[d])  # the slider boxes' farthest corner from the axis
        box_circ = np.empty((s, K, 3))
        for j in range(s):
            box_circ[j] = _circles(boxes[j])
            best = min(best, _nearest_first(boxes[j], box_circ[j], 0.0, box[d], qc, lower, turn, reach, best))
        enc[d] = best
        # every slider against the seat posts of the other sliders' springs
        best = math.inf
        for i in range(n):
            qc[0], qc[1], qc[2] = _circle(posts[d, i])
            for j in range(s):
                if slider_of[i] != j:
                    best = min(best, _nearest_first(boxes[j], box_circ[j], 0.0, posts[d, i], qc, lower, turn,
                                                    reach, best))
        post[d] = best
    return enc, post


#: What :func:`refined_min_kernel` minimises: the trochoid gap, the spring-element gaps, the smallest
#: |centreline|, minus the largest |centreline|, the tangent rate, minus the tangent rate.
TROCHOID, SPRING_GAPS, CENTERLINE, CENTERLINE_NEG, RATE, RATE_NEG = 0, 1, 2, 3, 4, 5
#: Length of the header of a spring element's row (n, sliders, od, w, r, k, L0, captured).
HEADER = 8


@njit(cache=True)
def _trochoid_gap(P, psi):
    """batch._trochoid_gap at one carrier angle for one design: the smallest gap of the planet's tip corners
    to the ring, inf where none is outside the ring's tip circle. P = (r_ref_r, rb_r, ra_r, e_r, ra_p, a_pr, Zp,
    Zr, inv_a, then cos and sin of the ten corners' angles on the planet, k 2 pi / Zp -+ psi_tip, k = -2..2):
    each corner's direction is the planet's turn beta rotated by its own angle (two products, not two more
    trigonometric calls); tan(acos(rb / r)) is sqrt(r^2 - rb^2) / rb."""
    r_ref_r, rb_r, ra_r, e_r, ra_p, a_pr, Zp, Zr, inv_a = P[0], P[1], P[2], P[3], P[4], P[5], P[6], P[7], P[8]
    pitch = 2 * math.pi / Zr
    beta = psi * (1 - Zr / Zp)
    cb, sb = math.cos(beta), math.sin(beta)
    cx, cy = a_pr * math.cos(psi), a_pr * math.sin(psi)
    eta0 = e_r / (2 * r_ref_r) + inv_a
    best = math.inf
    for q in range(10):
        co, so = P[9 + 2 * q], P[10 + 2 * q]
        x = cx + ra_p * (cb * co - sb * so)
        y = cy + ra_p * (sb * co + cb * so)
        r = math.sqrt(x * x + y * y)
        if r > ra_r:
            c = math.acos(min(1.0, rb_r / r))
            eta = eta0 - math.sqrt(max(0.0, r * r - rb_r * rb_r)) / rb_r + c
            off = abs((math.atan2(y, x) + pitch / 2) % pitch - pitch / 2)
            best = min(best, (eta - off) * r)
    return best


@njit(cache=True)
def _seats(P, theta, Sx, Sy):
    """The slider seats of a spring element's row P at angle theta into Sx, Sy; returns n."""
    n = int(P[0])
    s0 = HEADER + 2 * n
    c, s = math.cos(theta), math.sin(theta)
    for i in range(n):
        Sx[i] = P[s0 + 2 * i] * c - P[s0 + 2 * i + 1] * s
        Sy[i] = P[s0 + 2 * i] * s + P[s0 + 2 * i + 1] * c
    return n


@njit(cache=True)
def _curve_at(P, theta, Sx, Sy):
    """batch._curve at one angle for one design: (smallest |centreline|, largest |centreline|, tangent rate).
    P = (n, sliders, od, w, r, k, L0, captured, G (n, 2), S0 (n, 2), slider_of (n), phi (sliders)) flattened;
    Sx, Sy: scratch of n values at least, allocated once per design by the caller."""
    n = _seats(P, theta, Sx, Sy)
    k, L0, captured = P[5], P[6], P[7] == 1.0
    lo, hi, rate = math.inf, -math.inf, 0.0
    for i in range(n):
        gx, gy = P[HEADER + 2 * i], P[HEADER + 2 * i + 1]
        L = math.hypot(Sx[i] - gx, Sy[i] - gy)
        arm = (gx * Sy[i] - gy * Sx[i]) / L
        lo, hi = min(lo, abs(arm)), max(hi, abs(arm))
        delta = L0 - L
        active = captured or delta >= 0.0
        F = k * delta if active else 0.0
        rate += (k * arm**2 if active else 0.0) - F * ((gx * Sx[i] + gy * Sy[i]) - arm**2) / L
    return lo, hi, rate


@njit(cache=True)
def _gaps_at(P, theta, Sx, Sy):
    """batch._gaps' smallest gap at one angle for one design (row P as in :func:`_curve_at`)."""
    n = _seats(P, theta, Sx, Sy)
    ns, od, w, r = int(P[1]), P[2], P[3], P[4]
    g0, so, ph = HEADER, HEADER + 4 * n, HEADER + 5 * n
    best = math.inf
    for i in range(n):
        for j in range(i + 1, n):
            if P[so + i] != P[so + j]:
                d = segment_distance_scalar(P[g0 + 2 * i], P[g0 + 2 * i + 1], Sx[i], Sy[i],
                                            P[g0 + 2 * j], P[g0 + 2 * j + 1], Sx[j], Sy[j])
                best = min(best, d - od)
    half = od / 2 + 0.5e-3
    for i in range(n):
        for j in range(ns):
            if j == int(P[so + i]):
                continue
            ex, ey = math.cos(P[ph + j] + theta), math.sin(P[ph + j] + theta)
            d = segment_distance_scalar(P[g0 + 2 * i], P[g0 + 2 * i + 1], Sx[i], Sy[i],
                                        (r - half) * ex, (r - half) * ey, (r + half) * ex, (r + half) * ey)
            best = min(best, d - od / 2 - w / 2)
    return best


@njit(cache=True)
def _pick(kind, lo, hi, rate):
    if kind == CENTERLINE:
        return lo
    if kind == CENTERLINE_NEG:
        return -hi
    return rate if kind == RATE else -rate


@njit(cache=True)
def _value(kind, P, t, Sx, Sy):
    """The value of one kind at angle t for one design's row P."""
    if kind == TROCHOID:
        return _trochoid_gap(P, t)
    if kind == SPRING_GAPS:
        return _gaps_at(P, t, Sx, Sy)
    lo, hi, rate = _curve_at(P, t, Sx, Sy)
    return _pick(kind, lo, hi, rate)


@njit(cache=True)
def _values(kinds, P, t, Sx, Sy, out):
    """Every kind's value at angle t into out: the spring curve once for all the curve kinds."""
    lo, hi, rate, curve = 0.0, 0.0, 0.0, False
    for q in range(kinds.shape[0]):
        kind = kinds[q]
        if kind == TROCHOID or kind == SPRING_GAPS:
            out[q] = _value(kind, P, t, Sx, Sy)
            continue
        if not curve:
            lo, hi, rate = _curve_at(P, t, Sx, Sy)
            curve = True
        out[q] = _pick(kind, lo, hi, rate)


@njit(cache=True, parallel=True)
def refined_min_kernel(kinds, P, rng, points, zoom_steps, clip):
    """batch._refined_min for N designs (rows of P) and each of ``kinds``, one design per iteration: the
    smallest value over [-rng, rng] on ``points`` angles (shared by the kinds), then for each kind
    zoom_steps halvings of the step around its best angle so far. Returns (N, len(kinds))."""
    N, Q = P.shape[0], kinds.shape[0]
    out = np.empty((N, Q))
    for d in prange(N):
        R = rng[d]
        Sx, Sy = np.empty(P.shape[1]), np.empty(P.shape[1])  # scratch for the spring seats, once per design
        vals, best, best_t = np.empty(Q), np.full(Q, math.inf), np.zeros(Q)
        du = 2.0 / (points - 1)
        for q in range(points):
            u = -1.0 + q * du if q < points - 1 else 1.0  # np.linspace(-1, 1, points)
            _values(kinds, P[d], R * u, Sx, Sy, vals)
            for j in range(Q):
                if vals[j] < best[j] or q == 0:
                    best[j], best_t[j] = vals[j], R * u
        for j in range(Q):
            h = R * du / 2
            for _ in range(zoom_steps):
                tb, vb = best_t[j], math.inf
                for sgn in (-1.0, 1.0):
                    t = best_t[j] + h * sgn
                    if clip:
                        t = min(max(t, -R), R)
                    v = _value(kinds[j], P[d], t, Sx, Sy)
                    if v < vb:
                        vb, tb = v, t
                if vb < best[j]:
                    best[j], best_t[j] = vb, tb
                h = h / 2
            out[d, j] = best[j]
    return out
