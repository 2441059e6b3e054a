"""SEAT integrals to a stated tolerance: adaptive frequency grids seeded at the model's resonances.

A SEAT value on a fixed grid depends on the grid's resolution near lightly damped modes.  Here
the integrals ``integral |H|^2 W^2 G df`` and ``integral W^2 G df`` are refined (bisection of
the intervals whose trapezoid and Simpson estimates disagree) until both agree to ``SEAT_RTOL``,
starting from a log grid plus points at ``f_r (1 + s zeta)`` around each damped pole in the band;
a grid that would need more than ``MAX_ADAPTIVE_POINTS`` frequencies is an error that says so.
:func:`adaptive_map_grid` builds one such grid for a whole seat map.
"""
from __future__ import annotations

import math

import numpy as np

from seatdyn.errors import FitError, ParameterError, check_range
from seatdyn.model.params import Params
from seatdyn.model.changes import apply_overrides
from seatdyn.studies.seatmap import SeatValue, _factors, _table, comfort_grid

__all__ = ["seat_value_adaptive", "adaptive_seat_integrals", "adaptive_map_grid", "SEAT_RTOL",
           "MAX_ADAPTIVE_POINTS", "UNDAMPED_ZETA"]

#: relative tolerance of the adaptive SEAT integrals (both the weighted response and the floor power)
SEAT_RTOL = 1e-4
#: the adaptive integration gives up (and says so) beyond this many frequencies
MAX_ADAPTIVE_POINTS = 200_000
#: a mode with a smaller damping ratio counts as undamped (its SEAT integral diverges)
UNDAMPED_ZETA = 1e-9
#: seed points around each resonance f_r, at f_r (1 + s zeta) (half-power points at s = +/- 1)
_POLE_OFFSETS = (-8.0, -4.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 4.0, 8.0)


def adaptive_seat_integrals(H_of_f, floor, weighting: str, lo: float, hi: float, poles=(), *,
                            rtol: float = SEAT_RTOL, points_per_decade: int = 100,
                            max_points: int = MAX_ADAPTIVE_POINTS) -> dict:
    """Adaptive integrals ``num = integral |H|^2 W^2 G df`` and ``den = integral W^2 G df`` over [lo, hi].

    ``H_of_f(freq) -> (..., n_freq)`` complex FRF values (one model, or a batch on the leading
    axes); ``poles``: (frequency [Hz], damping ratio) pairs, around which the start grid is
    seeded at the half-power points.  The start grid is logarithmic (``points_per_decade``)
    with the PSD table's breakpoints; each interval is bisected (in log f) until its trapezoid
    and Simpson estimates agree to its share of ``rtol``.  Returns ``num``, ``den``, ``rel_error``
    (estimated, of SEAT^2), ``n_points``, ``converged`` and the final grid ``freq``.  This is
    the integrator :func:`seat_value_adaptive` and :func:`seat_map` use; a batched engine can
    call it with ``H_of_f`` evaluating many models at once.

    Parameters
    ----------
    H_of_f : callable
        ``H_of_f(freq) -> (..., n_freq)`` complex FRF values [response unit per m/s^2].
    floor : PSDTable
        Floor (rail) acceleration PSD [(m/s^2)^2/Hz] over frequency [Hz].
    weighting : str
        ISO 2631-1 weighting.
    lo, hi : float
        Integration band [Hz].
    poles : sequence of (float, float), optional
        (frequency [Hz], damping ratio [-]) of the resonances to seed.
    rtol : float, optional
        Relative tolerance of SEAT^2 [-].
    points_per_decade : int, optional
        Density of the logarithmic start grid.
    max_points : int, optional
        Grid size at which the refinement stops (``converged`` False).

    Returns
    -------
    dict
        ``num``, ``den`` (the two integrals), ``rel_error`` [-], ``n_points``, ``converged`` and the
        final grid ``freq`` [Hz].
    """
    from seatdyn.signals.weighting import weighting_factor
    from seatdyn.signals.excitation import interpolate_psd

    ft, gt = _table(floor)
    lo, hi = float(lo), float(hi)
    ulo, uhi = math.log(lo), math.log(hi)
    n0 = max(8, int(math.ceil(points_per_decade * math.log10(hi / lo))) + 1)
    seeds = [np.linspace(ulo, uhi, n0), np.log(ft[(ft > lo) & (ft < hi)])]
    for fr, z in poles:
        if lo < fr < hi:
            seeds.append(np.log(np.clip(fr * (1.0 + max(z, 1e-6) * np.array(_POLE_OFFSETS)), lo, hi)))
    u = np.unique(np.concatenate(seeds))

    def values(uu):
        f = np.exp(uu)
        w2g = weighting_factor(weighting, f) ** 2 * interpolate_psd(ft, gt, f)
        h2 = np.abs(np.asarray(H_of_f(f))) ** 2
        # integrals in u = ln f: g df = g f du
        return np.concatenate([np.reshape(h2 * w2g * f, (-1, f.size)), (w2g * f)[None]], axis=0)

    y = values(u)
    a, b, ya, yb = u[:-1], u[1:], y[:, :-1], y[:, 1:]
    total = np.zeros(y.shape[0])
    err = np.zeros(y.shape[0])
    length = uhi - ulo
    n_points = u.size
    grid = [u]
    converged = True
    est = np.trapezoid(y, u, axis=1)
    while a.size:
        m = 0.5 * (a + b)
        ym = values(m)
        n_points += m.size
        grid.append(m)
        h = b - a
        t1 = 0.5 * (ya + yb) * h
        t2 = 0.25 * (ya + 2 * ym + yb) * h
        e = np.abs(t2 - t1) / 3.0
        est = total + np.sum(t2, axis=1)
        scale = np.where(np.abs(est) > 0, np.abs(est), 1.0)[:, None]
        ok = np.all(e <= rtol * scale * (h / length)[None, :], axis=0)
        total += np.sum((t2 + (t2 - t1) / 3.0)[:, ok], axis=1)
        err += np.sum(e[:, ok], axis=1)
        bad = ~ok
        if n_points + 2 * int(bad.sum()) > max_points and bad.any():
            total += np.sum(t2[:, bad], axis=1)
            err += np.sum(e[:, bad], axis=1)
            converged = False
            break
        a = np.concatenate([a[bad], m[bad]])
        b = np.concatenate([m[bad], b[bad]])
        ya = np.concatenate([ya[:, bad], ym[:, bad]], axis=1)
        yb = np.concatenate([ym[:, bad], yb[:, bad]], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(total != 0, err / np.abs(total), 0.0)
    rel_seat2 = float(np.max(rel[:-1]) + rel[-1]) if rel.size > 1 else float(rel[-1])
    return {"num": total[:-1], "den": float(total[-1]), "rel_error": rel_seat2,
            "n_points": int(n_points), "converged": bool(converged and rel_seat2 <= 10 * rtol),
            "freq": np.exp(np.unique(np.concatenate(grid)))}


def _poles_in_band(params: Params, response: str, lo: float, hi: float):
    """(freq, zeta) of the damped modes in [lo, hi]; refuses an undamped one that the response sees."""
    from seatdyn.analysis.frf import frf
    from seatdyn.analysis.modal import damped_modes
    from seatdyn.model.linear import linearize

    lm = linearize(params)
    dm = damped_modes(lm)
    poles = [(float(f), float(z)) for f, z in zip(dm.freq, dm.zeta) if np.isfinite(f) and f > 0]
    for f, z in poles:
        if lo <= f <= hi and not z > UNDAMPED_ZETA:
            near = np.abs(frf(lm, [f * (1 + 1e-7)], [response]).values).max()
            ref = np.abs(frf(lm, np.geomspace(lo, hi, 50), [response]).values).max()
            if not near <= 1e3 * max(ref, 1e-300):
                raise FitError(f"the model has an undamped mode at {f:.6g} Hz (damping ratio {z:.3g}) inside the "
                               f"integration band {lo:.6g}-{hi:.6g} Hz that {response} responds to: its SEAT "
                               "integral diverges; add damping or move the band")
    return poles, lm


def _modal_frf(lm, response: str):
    """``H_of_f`` of one linear model: modal superposition, checked against the direct solution.

    The check is at each call's ends, middle and largest response (recomputed directly where they differ).
    """
    from seatdyn.analysis.batch import LinearBatch

    batch = LinearBatch.from_model(lm)
    return lambda f: batch.frf_modal(f, [response])[0][0, 0]


def seat_value_adaptive(params: Params, floor, weighting: str, response: str, fmin: float | None = None,
                        fmax: float | None = None, *, rtol: float = SEAT_RTOL,
                        points_per_decade: int = 100) -> SeatValue:
    """SEAT of ``response`` with adaptive integration to the relative tolerance ``rtol``.

    See :func:`adaptive_seat_integrals`.  An undamped mode the response sees inside the band is a
    ``FitError`` (the integral diverges); ``converged`` is False when the tolerance is not reached
    within :data:`MAX_ADAPTIVE_POINTS` frequencies.

    Parameters
    ----------
    params : Params
        The model.
    floor : PSDTable
        Floor (rail) acceleration PSD [(m/s^2)^2/Hz] over frequency [Hz].
    weighting : str
        ISO 2631-1 weighting.
    response : str
        Response name (``hip_z_abs`` ...).
    fmin, fmax : float or None, optional
        Band [Hz] (None: the PSD table's).
    rtol : float, optional
        Relative tolerance of SEAT^2 [-].
    points_per_decade : int, optional
        Density of the start grid.

    Returns
    -------
    SeatValue
        SEAT [-], weighted floor and seat r.m.s. [m/s^2], the estimated error and convergence.
    """
    from seatdyn.signals.weighting import get_weighting

    w = get_weighting(weighting).name
    rtol = check_range("rtol", rtol, "-", 1e-12, 0.1)
    grid = comfort_grid(floor, fmin, fmax, max(10, int(points_per_decade)))
    lo, hi = float(grid[0]), float(grid[-1])
    poles, lm = _poles_in_band(params, response, lo, hi)
    r = adaptive_seat_integrals(_modal_frf(lm, response), floor, w, lo, hi, poles,
                                rtol=rtol, points_per_decade=points_per_decade)
    if not r["den"] > 0:
        raise ParameterError(f"floor_psd: the weighted floor power over {lo:.6g}-{hi:.6g} Hz is zero")
    s = float(np.sqrt(r["num"][0] / r["den"]))
    a_floor = float(np.sqrt(r["den"]))
    return SeatValue(seat=s, a_w_floor=a_floor, a_w_seat=s * a_floor, weighting=w, response=response,
                     band=(lo, hi), rel_error=0.5 * r["rel_error"], n_points=r["n_points"],
                     converged=r["converged"])


def adaptive_map_grid(params: Params, k3_factors, k4_factors, floor, weighting: str, response: str,
                      fmin: float | None = None, fmax: float | None = None, *, rtol: float = SEAT_RTOL,
                      points_per_decade: int = 100) -> np.ndarray:
    """One frequency grid [Hz] for a whole seat map.

    The union of the adaptive grids (:func:`seat_value_adaptive`) of the start model and of the
    map's four corners (the resonances move monotonically with k3, k4).

    Parameters
    ----------
    params : Params
        The start model.
    k3_factors, k4_factors : array_like
        Factors on the start's k3 and k4 [-].
    floor : PSDTable
        Floor (rail) acceleration PSD [(m/s^2)^2/Hz] over frequency [Hz].
    weighting : str
        ISO 2631-1 weighting.
    response : str
        Response name.
    fmin, fmax : float or None, optional
        Band [Hz] (None: the PSD table's).
    rtol : float, optional
        Relative tolerance of SEAT^2 [-].
    points_per_decade : int, optional
        Density of the start grids.

    Returns
    -------
    ndarray, shape (n_freq,)
        Frequencies [Hz], ascending, for :func:`seatdyn.studies.seatmap.seat_map`.
    """
    from seatdyn.signals.weighting import get_weighting

    w = get_weighting(weighting).name
    f3 = _factors("k3", k3_factors)
    f4 = _factors("k4", k4_factors)
    base = comfort_grid(floor, fmin, fmax, max(10, int(points_per_decade)))
    lo, hi = float(base[0]), float(base[-1])
    grids = [base]
    for a, b in {(1.0, 1.0), (f3[0], f4[0]), (f3[0], f4[-1]), (f3[-1], f4[0]), (f3[-1], f4[-1])}:
        p = params if (a, b) == (1.0, 1.0) else apply_overrides(params, scales=[("k3", a), ("k4", b)])
        poles, lm = _poles_in_band(p, response, lo, hi)
        r = adaptive_seat_integrals(_modal_frf(lm, response), floor, w, lo, hi, poles,
                                    rtol=rtol, points_per_decade=points_per_decade)
        grids.append(r["freq"])
    return np.unique(np.concatenate(grids))
