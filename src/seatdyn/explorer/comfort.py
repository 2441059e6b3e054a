"""The explorer's adapter to the comfort functions: floor PSD, weightings, SEAT value and map.

Two models, as the rest of the page:

* about the nominal posture (no gravity options): :func:`seat` is ``seatdyn comfort``'s adaptive
  SEAT, :func:`seat_map_small` the k3, k4 map of :func:`seatdyn.studies.seatmap.seat_map`;
* about the static equilibrium (the gravity/settled options on): :func:`seat_settled` — each of the
  map's 25 models settles to its own equilibrium under the page's settings and its tangent model's
  FRF gives SEAT, by the library path of ``seatdyn population --settled`` and ``seatdyn sensitivity
  --output seat --settled`` (:func:`seatdyn.studies.metrics.metrics_chunk`).

Reached through :mod:`seatdyn.explorer.model` (which re-exports these names).
"""
from __future__ import annotations

import numpy as np

__all__ = ["SEAT_MAP_FACTORS", "SEAT_MAP_POINTS_PER_DECADE", "SETTLED_POINTS_PER_DECADE", "weighting_names",
           "read_floor_psd", "seat", "seat_map_small", "seat_settled"]

#: factors on k3 and k4 of the small SEAT map around the current point
SEAT_MAP_FACTORS = (0.5, 0.71, 1.0, 1.41, 2.0)
#: integration grid density of the small SEAT map [points per decade] (the SEAT value itself uses the
#: library default, as ``seatdyn comfort`` does)
SEAT_MAP_POINTS_PER_DECADE = 200
#: grid density of the settled SEAT value and map [points per decade]: the comfort grid's default
#: (:data:`seatdyn.studies.seatmap.DEFAULT_POINTS_PER_DECADE`, SEAT within 1e-4 of its refinement)
SETTLED_POINTS_PER_DECADE = 1000


def weighting_names() -> tuple:
    """Names of the ISO 2631-1 / 8041-1 frequency weightings the SEAT choice offers.

    Returns
    -------
    tuple of str
        ``Wk``, ``Wd`` ... as ``seatdyn comfort --weighting`` takes them.
    """
    from seatdyn.signals.weighting import weighting_names as names

    return names()


def read_floor_psd(path: str):
    """Floor PSD table from a CSV, as ``seatdyn comfort --floor-psd`` reads it.

    Parameters
    ----------
    path : str
        CSV with columns ``f [Hz]`` and ``psd [(m/s^2)^2/Hz]``.

    Returns
    -------
    PSDTable

    Raises
    ------
    ParameterError
        A missing or malformed file (the CLI's message).
    """
    from seatdyn.io.excitation import read_psd

    return read_psd(path)


def seat(p, floor, weighting: str, response: str) -> dict:
    """SEAT value as ``seatdyn comfort`` computes it (the adaptive integration with its defaults).

    Parameters
    ----------
    p : Params
        The model (linearized about the nominal posture, as ``seatdyn comfort``).
    floor : PSDTable
        Floor (rail) acceleration PSD [(m/s^2)^2/Hz].
    weighting : str
        ISO 2631-1 weighting (``Wk`` ...).
    response : str
        Response name (``hip_z_abs`` ...).

    Returns
    -------
    dict
        ``seat_value`` [-], ``a_w_floor`` and ``a_w_seat`` [m/s^2], ``weighting``, ``response``,
        ``band_hz`` (lo, hi) [Hz].
    """
    from seatdyn.studies.seat_adaptive import SEAT_RTOL, seat_value_adaptive

    sv = seat_value_adaptive(p, floor, weighting, response, rtol=SEAT_RTOL, points_per_decade=1000)
    return {"seat_value": sv.seat, "a_w_floor": sv.a_w_floor, "a_w_seat": sv.a_w_seat,
            "weighting": sv.weighting, "response": sv.response, "band_hz": tuple(sv.band)}


def seat_map_small(p, floor, weighting: str, response: str) -> dict:
    """SEAT over the k3, k4 factors :data:`SEAT_MAP_FACTORS` around ``p`` (coarser integration grid).

    Parameters
    ----------
    p : Params
        The model at factors (1, 1).
    floor : PSDTable
        Floor acceleration PSD [(m/s^2)^2/Hz].
    weighting : str
        ISO 2631-1 weighting.
    response : str
        Response name.

    Returns
    -------
    dict
        ``k3_factors``, ``k4_factors`` [-], ``k3``, ``k4`` [N/m], ``seat`` (n3, n4) [-], ``minimum``.
    """
    from seatdyn.studies.seatmap import comfort_grid, seat_map

    grid = comfort_grid(floor, points_per_decade=SEAT_MAP_POINTS_PER_DECADE)
    m = seat_map(p, SEAT_MAP_FACTORS, SEAT_MAP_FACTORS, floor, weighting, response, grid)
    return {"k3_factors": np.asarray(m.k3_factors), "k4_factors": np.asarray(m.k4_factors),
            "k3": np.asarray(m.k3), "k4": np.asarray(m.k4), "seat": np.asarray(m.seat),
            "minimum": m.minimum}




def _map_minimum(f3, f4, k3, k4, s) -> dict:
    """Smallest finite SEAT of the map; ``on_edge`` also when beside a point without a value."""
    i, j = np.unravel_index(np.nanargmin(s), s.shape)
    pad = np.pad(s, 1, constant_values=np.nan)
    edge = bool(np.isnan(pad[i:i + 3, j:j + 3]).any())  # the grid's edge or a missing neighbour
    return {"k3_factor": float(f3[i]), "k4_factor": float(f4[j]), "k3": float(k3[i]), "k4": float(k4[j]),
            "seat_value": float(s[i, j]), "on_edge": edge}


def seat_settled(p, floor, weighting: str, response: str, settings) -> tuple:
    """SEAT and the small SEAT map about each model's own static equilibrium under ``settings``.

    The 25 models of the map (k3, k4 of ``p`` times :data:`SEAT_MAP_FACTORS`; a spring with a
    force-deflection law has the law's force scaled by the same factor,
    :func:`seatdyn.model.batch_laws.law_scales`) settle in one vectorized solve and their tangent
    models' FRFs give SEAT on one grid of :data:`SETTLED_POINTS_PER_DECADE` points per decade:
    the library path of ``seatdyn sensitivity --output seat --settled``
    (:func:`seatdyn.studies.metrics.make_spec`, :func:`~seatdyn.studies.metrics.metrics_chunk`).
    The SEAT value is the map's centre (factors 1, 1), i.e. ``p`` itself.

    Parameters
    ----------
    p : Params
        The model with the page's changes (factors 1, 1).
    floor : PSDTable
        Floor (rail) acceleration PSD [(m/s^2)^2/Hz].
    weighting : str
        ISO 2631-1 weighting (``Wk`` ...).
    response : str
        Response name (``hip_z_abs`` ...).
    settings : GravitySettings
        Gravity, reading, laws and neck stiffness (:func:`seatdyn.explorer.settled.settings`).

    Returns
    -------
    (dict, dict)
        The SEAT value as :func:`seat` gives it (``seat_value`` [-], ``a_w_floor``, ``a_w_seat``
        [m/s^2], ``weighting``, ``response``, ``band_hz`` [Hz]) plus ``hip_sink`` [m] and ``model`` (the
        settings in words); the map as
        :func:`seat_map_small` gives it, with NaN where a model has no static equilibrium, and
        ``n_missing`` (their number) and ``missing_error`` (the first one's one-line reason, '' if none).

    Raises
    ------
    ParameterError, FitError, DataError
        ``p`` itself has no static equilibrium (its one-line reason), settings the model cannot use,
        k3 or k4 not positive.
    """
    from seatdyn.errors import DataError, FitError
    from seatdyn.model.element_model import describe_settings
    from seatdyn.studies.metrics import make_spec, metrics_chunk
    from seatdyn.studies.seatmap import map_vectors, weighted_floor_rms

    if not (p.k3 > 0 and p.k4 > 0):
        raise DataError(f"k3 = {p.k3:.6g}, k4 = {p.k4:.6g} [N/m]: factors need positive springs")
    f3 = f4 = np.asarray(SEAT_MAP_FACTORS, dtype=float)
    P = map_vectors(p, f3, f4)
    spec = make_spec(p, response, floor=floor, weighting=weighting, modes=False, settings=settings,
                     points_per_decade=SETTLED_POINTS_PER_DECADE)
    res = metrics_chunk(P, spec)
    s = np.asarray(res["seat"], dtype=float).reshape(f3.size, f4.size)
    errors = np.asarray(res["settle_error"]).reshape(s.shape)
    c = (f3.size // 2, f4.size // 2)
    if not np.isfinite(s[c]):
        raise FitError(str(errors[c]) or "the current model has no static equilibrium")
    missing = ~np.isfinite(s)
    a_floor = weighted_floor_rms(spec.freq[spec.seat_idx], floor, spec.weighting)
    sv = {"seat_value": float(s[c]), "a_w_floor": a_floor, "a_w_seat": float(s[c]) * a_floor,
          "weighting": spec.weighting, "response": response, "band_hz": spec.seat_band,
          "hip_sink": float(np.asarray(res["hip_sink"]).reshape(s.shape)[c]), "model": describe_settings(settings)}
    k3, k4 = f3 * p.k3, f4 * p.k4
    mp = {"k3_factors": f3, "k4_factors": f4, "k3": k3, "k4": k4, "seat": s,
          "minimum": _map_minimum(f3, f4, k3, k4, s), "n_missing": int(missing.sum()),
          "missing_error": str(errors[missing][0]) if missing.any() else ""}
    return sv, mp
