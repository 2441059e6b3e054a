"""SEAT value of a model on a floor PSD, and the design map of SEAT over the cushion springs (k3, k4).

The paper's introduction (Sec. 1) names what seat designers cannot answer today: "what
stiffness variations are desirable for particular occupants".  With the linear model and a
floor (rail) acceleration PSD ``G`` the SEAT value of a response (Griffin 1990, ch. 9, p. 405
— the paper's Ref. 1) is

    SEAT = sqrt( integral |H|^2 W^2 G df / integral W^2 G df )        [-]

(:func:`seatdyn.signals.comfort.seat_value_from_frf`) with ``W`` an ISO 2631-1 weighting (``Wk`` for
vertical vibration on the seat).  :func:`seat_map` evaluates it over a grid of factors on k3
and k4 (the foam under the ischial tuberosities and under the thighs, Sec. 3.4.1) with all
FRFs of the grid in batched solves, and marks the minimum.

The integrals run over a logarithmic grid (:func:`comfort_grid`) that spans the PSD table
(the PSD is zero outside it) with ``points_per_decade`` points per decade; integrals to a stated
tolerance on adaptive grids are :mod:`seatdyn.studies.seat_adaptive`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from seatdyn._arrays import freeze_fields
from seatdyn.errors import DataError, ParameterError, check_range
from seatdyn.model.params import Params, to_vector
from seatdyn.studies.variations import by_factor, parameter_vectors

__all__ = ["SeatValue", "SeatMap", "comfort_grid", "seat_value", "seat_map", "weighted_floor_rms", "map_vectors",
           "DEFAULT_POINTS_PER_DECADE", "BATCH", "check_seat_map_budget"]

#: default grid density: 1000 points per decade (steps of 0.23 %; a mode with zeta = 0.02 has a
#: half-power band of 4 %, i.e. 17 points) — SEAT changes by < 1e-4 on refining (tests)
DEFAULT_POINTS_PER_DECADE = 1000
#: parameter sets per batched solve (bounds the memory of one solve to ~ BATCH * n_freq * n^2)
BATCH = 16


@dataclass(frozen=True, eq=False)
class SeatValue:
    """SEAT value of one response.

    Attributes
    ----------
    seat : float
        SEAT [-]
    a_w_floor : float
        weighted r.m.s. floor acceleration sqrt(integral W^2 G df) [m/s^2]
    a_w_seat : float
        weighted r.m.s. response acceleration sqrt(integral |H|^2 W^2 G df) [m/s^2]
    weighting : str
    response : str
    band : (float, float)
        frequency range of the integrals [Hz]
    """

    seat: float
    a_w_floor: float
    a_w_seat: float
    weighting: str
    response: str
    band: tuple
    #: estimated relative error of the SEAT integrals, frequencies used, and whether the adaptive
    #: integration reached its tolerance (NaN / 0 / True for a fixed grid)
    rel_error: float = float("nan")
    n_points: int = 0
    converged: bool = True

    def to_dict(self) -> dict:
        """SEAT [-], weighted floor and seat a_w [m/s^2], band [Hz] and the integration's accuracy as a mapping.

        Returns
        -------
        dict
            SEAT [-], weighted floor and seat a_w [m/s^2], ``weighting``, ``response``, ``band_hz`` [Hz],
            ``integration_rel_error`` [-], ``integration_points`` and ``integration_converged``.
        """
        return {"seat_value": self.seat, "a_w_floor": self.a_w_floor, "a_w_seat": self.a_w_seat,
                "weighting": self.weighting, "response": self.response, "band_hz": list(self.band),
                "integration_rel_error": self.rel_error, "integration_points": self.n_points,
                "integration_converged": self.converged}


def _table(floor):
    f = np.asarray(floor.freq, dtype=float)
    g = np.asarray(floor.psd, dtype=float)
    return f, g


def comfort_grid(floor, fmin: float | None = None, fmax: float | None = None,
                 points_per_decade: int = DEFAULT_POINTS_PER_DECADE) -> np.ndarray:
    """Logarithmic frequency grid [Hz] over the floor PSD table, clipped to [fmin, fmax].

    Parameters
    ----------
    floor : PSDTable
        (``freq`` [Hz], ``psd`` [(m/s^2)^2/Hz]; :func:`seatdyn.io.excitation.read_psd`)
    fmin, fmax : float or None
        limits [Hz] (None: the table's)
    points_per_decade : int

    Returns
    -------
    ndarray, shape (n_freq,)
        Frequencies [Hz], ascending, inside both the table and [fmin, fmax].
    """
    ft, _ = _table(floor)
    lo = ft[0] if fmin is None else max(check_range("fmin", fmin, "Hz", 0.0, None, lo_open=True), ft[0])
    hi = ft[-1] if fmax is None else min(check_range("fmax", fmax, "Hz", 0.0, None, lo_open=True), ft[-1])
    if not lo < hi:
        raise ParameterError(f"frequency range {lo:.6g}-{hi:.6g} Hz is empty: the floor PSD covers "
                             f"{ft[0]:.6g}-{ft[-1]:.6g} Hz")
    if isinstance(points_per_decade, bool) or int(points_per_decade) != points_per_decade or points_per_decade < 10:
        raise ParameterError(f"points_per_decade = {points_per_decade!r} [-] is not allowed: an integer >= 10")
    n = max(3, int(math.ceil(points_per_decade * math.log10(hi / lo))) + 1)
    return np.geomspace(lo, hi, n)


def weighted_floor_rms(freq, floor, weighting: str) -> float:
    """sqrt(integral W^2 G df) [m/s^2] on ``freq`` (trapezoid rule, as the SEAT formula).

    Parameters
    ----------
    freq : ndarray, shape (n_freq,)
        Integration grid [Hz].
    floor : PSDTable
        Floor (rail) acceleration PSD [(m/s^2)^2/Hz] over frequency [Hz].
    weighting : str
        ISO 2631-1 weighting (``"Wk"`` ...).

    Returns
    -------
    float
        Weighted floor r.m.s. acceleration [m/s^2].
    """
    from seatdyn.signals.weighting import weighting_factor
    from seatdyn.signals.excitation import interpolate_psd

    ft, gt = _table(floor)
    w2g = weighting_factor(weighting, freq) ** 2 * interpolate_psd(ft, gt, freq)
    return float(np.sqrt(np.trapezoid(w2g, freq)))


def _seat_batch(head: bool, P, freq, floor, weighting, response, progress=None) -> np.ndarray:
    """SEAT of each parameter vector of ``P`` (N, n_params) of the model ``head``.

    FRFs by modal superposition, checked against the direct solution
    (:meth:`~seatdyn.analysis.batch.LinearBatch.frf_modal`).
    """
    from seatdyn.analysis.batch import LinearBatch
    from seatdyn.signals.comfort import seat_value_from_frf

    ft, gt = _table(floor)
    out = np.empty(len(P))
    for i in range(0, len(P), BATCH):
        H = LinearBatch.from_vectors(head, P[i:i + BATCH]).frf_modal(freq, [response])[0][:, 0]
        out[i:i + BATCH] = np.atleast_1d(seat_value_from_frf(freq, H, ft, gt, weighting))
        if progress is not None:
            progress(min(i + BATCH, len(P)), len(P))
    return out


def map_vectors(params: Params, k3_factors, k4_factors) -> np.ndarray:
    """Parameter vectors of the seat-map models: k3, k4 of ``params`` times each pair of factors.

    Parameters
    ----------
    params : Params
        The start model (factors 1, 1).
    k3_factors, k4_factors : array_like, shape (n3,), (n4,)
        Factors on k3 and k4 [-].

    Returns
    -------
    ndarray, shape (n3 * n4, n_params)
        Row ``i * n4 + j`` for factors (k3_factors[i], k4_factors[j]): the vectors of
        ``apply_overrides(params, scales=[("k3", a), ("k4", b)])``, set column-wise.
    """
    f3, f4 = np.atleast_1d(np.asarray(k3_factors, float)), np.atleast_1d(np.asarray(k4_factors, float))
    table = np.array([(a, b) for a in f3 for b in f4])
    return parameter_vectors(params, (by_factor("k3", f3), by_factor("k4", f4)), table)[0]


#: memory of one seat-map cell (its Params and bookkeeping) [bytes]
CELL_BYTES = 4096


def check_seat_map_budget(n3: int, n4: int, n_freq: int, n_models: int = 1) -> None:
    """Refuse (``ParameterError``, :mod:`seatdyn.limits`) a map whose memory or time estimate is above the limits.

    Parameters
    ----------
    n3, n4 : int
        Grid points on the k3 and k4 factors.
    n_freq : int
        Frequencies per FRF.
    n_models : int, optional
        Models per grid point (start grids of an adaptive map count too).
    """
    from seatdyn.limits import RATES, check_memory, check_time

    cells = float(n3) * float(n4)
    value = f"{n3} x {n4} factors"
    check_memory("seat-map grid (--k3 x --k4)", value,
                 cells * CELL_BYTES + BATCH * n_freq * 3 * 16.0 * 49)
    check_time("seat-map grid (--k3 x --k4)", value,
               n_models * cells * (n_freq / RATES["model_frf"] + 1.0 / RATES["model_build"]))


def seat_value(params: Params, floor, weighting: str, response: str, freq) -> SeatValue:
    """SEAT value of ``response`` of the model ``params`` on the floor PSD ``floor``.

    Parameters
    ----------
    params : Params
    floor : PSDTable
        floor (rail) acceleration PSD
    weighting : str
        ISO 2631-1 weighting (``"Wk"`` ...)
    response : str
        response name (``hip_z_abs`` ...)
    freq : ndarray (n_freq,)
        integration grid [Hz] (:func:`comfort_grid`)

    Returns
    -------
    SeatValue
        SEAT [-] and the weighted floor and seat r.m.s. [m/s^2].
    """
    from seatdyn.signals.weighting import get_weighting

    w = get_weighting(weighting).name
    freq = np.asarray(freq, dtype=float)
    s = float(_seat_batch(params.head, to_vector(params)[None], freq, floor, w, response)[0])
    a_floor = weighted_floor_rms(freq, floor, w)
    return SeatValue(seat=s, a_w_floor=a_floor, a_w_seat=s * a_floor, weighting=w, response=response,
                     band=(float(freq[0]), float(freq[-1])))


@dataclass(frozen=True, eq=False)
class SeatMap:
    """SEAT over a grid of factors on k3 and k4.

    Attributes
    ----------
    label : str
    k3_factors : ndarray (n3,), k4_factors : ndarray (n4,)
        factors on the start's k3, k4 [-]
    k3, k4 : ndarray (n3,), (n4,)
        the spring values [N/m]
    seat : ndarray (n3, n4)
        SEAT [-], axis 0 k3, axis 1 k4
    seat_start : float
        SEAT of the start model (factors 1, 1) [-]
    a_w_floor : float
        [m/s^2]
    weighting, response : str
    """

    label: str
    k3_factors: np.ndarray
    k4_factors: np.ndarray
    k3: np.ndarray
    k4: np.ndarray
    seat: np.ndarray
    seat_start: float
    a_w_floor: float
    weighting: str
    response: str

    def __post_init__(self):
        """Make the array fields read-only (results are values, not buffers)."""
        freeze_fields(self)

    @property
    def argmin(self) -> tuple:
        """(i, j): index of the smallest SEAT on the grid."""
        return tuple(int(v) for v in np.unravel_index(int(np.argmin(self.seat)), self.seat.shape))

    @property
    def minimum(self) -> dict:
        """Grid minimum: factors, spring values [N/m], SEAT and whether it lies on the grid's edge."""
        i, j = self.argmin
        edge = i in (0, self.seat.shape[0] - 1) or j in (0, self.seat.shape[1] - 1)
        return {"k3_factor": float(self.k3_factors[i]), "k4_factor": float(self.k4_factors[j]),
                "k3": float(self.k3[i]), "k4": float(self.k4[j]), "seat_value": float(self.seat[i, j]),
                "on_edge": bool(edge)}

    def to_dict(self) -> dict:
        """The seat map as a mapping: k3, k4 [N/m] and their factors, SEAT [-] per point, the minimum.

        Returns
        -------
        dict
            ``label``, ``response``, ``weighting``, ``k3_factors``/``k4_factors`` [-], ``k3``/``k4`` [N/m],
            ``seat_value`` (n3, n4) [-], ``seat_value_start`` [-], ``a_w_floor`` [m/s^2] and the ``minimum``.
        """
        return {"label": self.label, "response": self.response, "weighting": self.weighting,
                "k3_factors": self.k3_factors, "k4_factors": self.k4_factors, "k3": self.k3, "k4": self.k4,
                "seat_value": self.seat, "seat_value_start": self.seat_start, "a_w_floor": self.a_w_floor,
                "minimum": self.minimum}


def _factors(name, values) -> np.ndarray:
    v = np.asarray(values, dtype=float).ravel()
    if v.size < 1:
        raise ParameterError(f"{name} factors: give at least one")
    for x in v:
        check_range(f"{name} factor", x, "-", 0.0, None, lo_open=True)
    if np.any(np.diff(v) <= 0):
        raise ParameterError(f"{name} factors must be strictly increasing, got {', '.join(f'{x:g}' for x in v)}")
    return v


def seat_map(params: Params, k3_factors, k4_factors, floor, weighting: str, response: str, freq,
             label: str = "", progress=None) -> SeatMap:
    """SEAT of ``response`` for every (k3, k4) = (f3 k3_0, f4 k4_0), f3 in ``k3_factors``, f4 in ``k4_factors``.

    The other parameters (the cushion positions la, lb and dampers c3, c4 included) keep their
    values.

    Parameters
    ----------
    params : Params
        The start model (factors 1, 1).
    k3_factors, k4_factors : array_like, shape (n3,), (n4,)
        Factors on k3 and k4 [-].
    floor : PSDTable
        Floor (rail) acceleration PSD [(m/s^2)^2/Hz].
    weighting : str
        ISO 2631-1 weighting (``"Wk"`` ...).
    response : str
        Response name (``hip_z_abs`` ...).
    freq : array_like, shape (n_freq,)
        Integration grid [Hz] (:func:`comfort_grid` or :func:`adaptive_map_grid`).
    label : str, optional
        Name shown in reports.
    progress : callable, optional
        ``progress(done, total)`` as the models of the map are evaluated (in batches).

    Returns
    -------
    SeatMap
        SEAT [-] per (k3, k4) point, shape (n3, n4), with the start value and the minimum.
    """
    from seatdyn.signals.weighting import get_weighting

    w = get_weighting(weighting).name
    f3 = _factors("k3", k3_factors)
    f4 = _factors("k4", k4_factors)
    if not (params.k3 > 0 and params.k4 > 0):
        raise DataError(f"k3 = {params.k3:.6g}, k4 = {params.k4:.6g} [N/m]: factors need positive springs")
    freq = np.asarray(freq, dtype=float)
    check_seat_map_budget(f3.size, f4.size, freq.size)
    P = np.vstack([map_vectors(params, f3, f4), to_vector(params)])  # the map's models, then the start
    seat = _seat_batch(params.head, P, freq, floor, w, response, progress=progress)
    return SeatMap(label=label, k3_factors=f3, k4_factors=f4, k3=f3 * params.k3, k4=f4 * params.k4,
                   seat=seat[:-1].reshape(f3.size, f4.size), seat_start=float(seat[-1]),
                   a_w_floor=weighted_floor_rms(freq, floor, w), weighting=w, response=response)
