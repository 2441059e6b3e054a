"""Occupants of other sizes: scale the occupant's segments of a preset, keep the seat.

Every field of :class:`~seatdyn.model.params.Params` is listed once in :data:`FIELD_ROLES`
with its *role* and its *dimension* (exponents of mass and length; time is never scaled):

* ``occupant`` — a property of the body: segment masses (scale with body mass), segment
  lengths and mass-centre distances (scale with stature), inertias (segment mass x length^2),
  the joint friction moments and the foot's free length;
* ``seat`` — the seat, the cushion, the contact positions on the seat and the nominal hip
  position in the seat (the seat is not scaled: a different occupant sits in the same seat);
* ``angle`` — posture angles and directions (dimensionless, kept);
* ``option`` — flags and readings (``head``, ``seatback_inertia``).

Scaling rule of :func:`scale_occupant` for stature ratio lambda = S / S_ref and body-mass
ratio mu = M / M_ref:

* ``m1..m4`` — ``m_i = m_i,ref * mu`` with the reference's own mass fractions, or
  ``m_i = M * f_i`` with published sex-specific fractions f_i (:data:`SEGMENT_FRACTIONS`);
* ``I1..I4`` — ``I_i = I_i,ref * (m_i / m_i,ref) * lambda^2`` (inertia as mass x length^2);
* ``l1 l23 l3 l45 l4 l67 l6 foot_length`` — ``* lambda``;
* ``Tmax1..3`` — ``* mu * lambda^2`` (dynamic similarity: a joint moment [N m] of a body
  scaled in mass and length with time unchanged; keeps each joint's damping ratio; a choice,
  there is no published friction scaling for human joints);
* everything else — unchanged.

At the reference's stature and mass every factor is exactly 1.0 and the result equals the
reference exactly.  The dimensional exponents serve a second purpose: scaling *every* field
(occupant and seat) by ``mu^a lambda^b`` leaves every natural frequency of this gravity-free
model unchanged (M and K scale alike), which a test checks — it catches a field given the
wrong dimension.

The reference's stature and body mass come from the preset's ``[meta]`` keys
``occupant_stature`` [m] and ``occupant_mass`` [kg] (and ``occupant_sex``), with their sources
under the same names in ``[sources]``; the presets ``small-female``, ``mid-male`` and
``large-male`` carry them (the Hybrid III 5th female, 50th male and 95th male).
"""
from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass

import numpy as np

from seatdyn.errors import ParameterError, check_choice, check_range
from seatdyn.model.params import Params
from seatdyn.model.presets import _read_toml

__all__ = ["FIELD_ROLES", "OCCUPANT_MASSES", "OCCUPANT_INERTIAS", "OCCUPANT_LENGTHS", "OCCUPANT_FRICTION",
           "SEGMENT_FRACTIONS", "SEXES", "OccupantSize", "occupant_size", "scale_occupant", "scale_all",
           "occupant_factors", "scale_vectors", "occupant_preset_text",
           "check_fits_seat"]

#: field -> (role, mass exponent, length exponent); ``None`` exponents: not a number
FIELD_ROLES = {
    "head": ("option", None, None),
    "m1": ("occupant", 1, 0), "m2": ("occupant", 1, 0), "m3": ("occupant", 1, 0), "m4": ("occupant", 1, 0),
    "ms": ("seat", 1, 0),
    "I1": ("occupant", 1, 2), "I2": ("occupant", 1, 2), "I3": ("occupant", 1, 2), "I4": ("occupant", 1, 2),
    "Js": ("seat", 1, 2),
    "seatback_inertia": ("option", None, None),
    "l1": ("occupant", 0, 1), "l23": ("occupant", 0, 1), "l3": ("occupant", 0, 1), "l45": ("occupant", 0, 1),
    "l4": ("occupant", 0, 1), "l67": ("occupant", 0, 1), "l6": ("occupant", 0, 1),
    "ll": ("seat", 0, 1), "lsg": ("seat", 0, 1), "lk": ("seat", 0, 1), "lm": ("seat", 0, 1),
    "lo": ("seat", 0, 1), "lp": ("seat", 0, 1), "lq": ("seat", 0, 1),
    "beta": ("angle", 0, 0),
    "xi0": ("seat", 0, 1), "zeta0": ("seat", 0, 1),
    "th10": ("angle", 0, 0), "th20": ("angle", 0, 0), "th30": ("angle", 0, 0), "th40": ("angle", 0, 0),
    "ths0": ("angle", 0, 0),
    "delta": ("seat", 0, 1), "la": ("seat", 0, 1), "lb": ("seat", 0, 1),
    "k3": ("seat", 1, 0), "k4": ("seat", 1, 0), "c3": ("seat", 1, 0), "c4": ("seat", 1, 0),
    "cushion_xg": ("seat", 0, 1), "cushion_Kb": ("seat", 1, 0), "cushion_Kp": ("seat", 1, 2),
    "cushion_Cb": ("seat", 1, 0), "cushion_Cp": ("seat", 1, 2),
    "k1": ("seat", 1, 0), "k2": ("seat", 1, 0), "k5": ("seat", 1, 0), "ks": ("seat", 1, 2),
    "c1": ("seat", 1, 0), "c2": ("seat", 1, 0), "c5": ("seat", 1, 0),
    "Tmax1": ("occupant", 1, 2), "Tmax2": ("occupant", 1, 2), "Tmax3": ("occupant", 1, 2),
    "omega0": ("occupant", 0, 0),
    "foot_angle": ("angle", 0, 0), "foot_length": ("occupant", 0, 1),
}
OCCUPANT_MASSES = ("m1", "m2", "m3", "m4")
OCCUPANT_INERTIAS = ("I1", "I2", "I3", "I4")          # I_i belongs to m_i
OCCUPANT_LENGTHS = ("l1", "l23", "l3", "l45", "l4", "l67", "l6", "foot_length")
OCCUPANT_FRICTION = ("Tmax1", "Tmax2", "Tmax3")
SEXES = ("female", "male")

_LB = 0.45359237  # kg per pound (exact)
#: Hybrid III 5th-percentile female segment weights [lb] (NHTSA, "Hybrid III 5th Percentile Female",
#: segment and assembly weights): head 8.23; neck 2.0, upper torso 26.5, lower torso 29.2, upper arms
#: 5.2, lower arms and hands 5.2 (-> m2: torso, neck, pelvis and arms); upper legs 13.8 (-> m3);
#: lower legs and feet 17.9 (-> m4); total 108.03
_H3_5F_LB = (8.23, 2.0 + 26.5 + 29.2 + 5.2 + 5.2, 13.8, 17.9)
#: Table A.1 (50th percentile male, the paper's Ref. 36: the Hybrid III): m1..m4 [kg], total 78.149
_H3_50M_KG = (4.536, 50.298, 11.975, 11.340)
#: sex -> (fractions of body mass of m1..m4, source)
SEGMENT_FRACTIONS = {
    "female": (tuple(w / sum(_H3_5F_LB) for w in _H3_5F_LB),
               "Hybrid III 5th percentile female segment weights (NHTSA, Hybrid III 5th Percentile Female: "
               "head 8.23; neck, torso and arms 68.1; upper legs 13.8; lower legs and feet 17.9 lb of 108.03)"),
    "male": (tuple(m / sum(_H3_50M_KG) for m in _H3_50M_KG),
             "Table A.1, 50th percentile male (the Hybrid III 50th male, the paper's Ref. 36)"),
}


@dataclass(frozen=True, eq=False)
class OccupantSize:
    """Stature [m], body mass [kg] and sex ('female', 'male' or '') of a preset's occupant."""

    stature: float
    mass: float
    sex: str = ""
    sources: dict = dataclasses.field(default_factory=dict)

    def to_dict(self) -> dict:
        """The size as a mapping.

        Returns
        -------
        dict
            ``stature`` [m], ``mass`` [kg], ``sex`` and ``sources`` (where each value came from).
        """
        return {"stature": self.stature, "mass": self.mass, "sex": self.sex, "sources": dict(self.sources)}


def _preset_chain(name_or_path: str, depth: int = 0):
    """[(meta, sources)] of a preset and the presets it extends, the preset itself first."""
    if depth > 10:
        raise ParameterError(f"preset {name_or_path!r}: 'extends' chain longer than 10 (a cycle?)")
    data, folder = _read_toml(name_or_path)
    meta, sources = data.get("meta", {}), data.get("sources", {})
    out = [(meta, sources)]
    parent = meta.get("extends")
    if parent:
        if folder and not os.path.isabs(parent) and parent.endswith(".toml"):
            parent = os.path.join(folder, parent)
        out += _preset_chain(parent, depth + 1)
    return out


def occupant_size(preset: str, stature=None, mass=None, sex=None) -> OccupantSize:
    """The occupant's stature and mass of a preset.

    Read from the preset's ``[meta]`` table (``occupant_stature``, ``occupant_mass``, ``occupant_sex``),
    inherited through ``extends``; values given here take precedence.

    Parameters
    ----------
    preset : str
        Preset name or path of a TOML preset.
    stature : float, optional
        Stature [m] overriding the preset's.
    mass : float, optional
        Body mass [kg] overriding the preset's.
    sex : str, optional
        ``"male"`` or ``"female"``, overriding the preset's.

    Returns
    -------
    OccupantSize

    Raises
    ------
    ParameterError
        If the preset (or one it extends) does not exist, or gives no stature or mass.
    """
    found = {}
    srcs = {}
    for meta, sources in _preset_chain(preset):
        for key in ("occupant_stature", "occupant_mass", "occupant_sex"):
            if key not in found and key in meta:
                found[key] = meta[key]
                srcs[key] = sources.get(key, f"preset {preset!r}")
    if stature is not None:
        found["occupant_stature"], srcs["occupant_stature"] = stature, "given"
    if mass is not None:
        found["occupant_mass"], srcs["occupant_mass"] = mass, "given"
    if sex is not None:
        found["occupant_sex"] = sex
    missing = [k for k in ("occupant_stature", "occupant_mass") if k not in found]
    if missing:
        raise ParameterError(f"preset {preset!r} does not say its occupant's {' and '.join(missing)} "
                             "([meta] occupant_stature [m], occupant_mass [kg]); use small-female, mid-male or "
                             "large-male as the reference, or give --reference-stature and --reference-mass")
    s = check_range("reference stature", found["occupant_stature"], "m", 0.5, 2.5)
    m = check_range("reference mass", found["occupant_mass"], "kg", 10.0, 300.0)
    sx = str(found.get("occupant_sex", ""))
    if sx:
        check_choice("occupant_sex", sx, SEXES)
    return OccupantSize(stature=s, mass=m, sex=sx, sources=srcs)


def occupant_factors(ref: Params, ref_size: OccupantSize, stature, mass, sex=None):
    """Scale factors of the occupant fields for occupants of ``stature`` [m] and ``mass`` [kg].

    Parameters
    ----------
    ref : Params
        the reference model
    ref_size : OccupantSize
        its occupant's stature and mass
    stature, mass : float or ndarray (N,)
    sex : None, 'female' or 'male'
        None: the reference's mass fractions

    Returns
    -------
    dict field -> factor (float or ndarray (N,)) for every scaled field
    """
    lam = np.asarray(stature, dtype=float) / ref_size.stature
    mu = np.asarray(mass, dtype=float) / ref_size.mass
    out = {}
    if sex is None:
        seg = {n: mu for n in OCCUPANT_MASSES}
    else:
        check_choice("sex", sex, SEXES)
        fr = SEGMENT_FRACTIONS[sex][0]
        seg = {n: np.asarray(mass, dtype=float) * f / getattr(ref, n) for n, f in zip(OCCUPANT_MASSES, fr)}
    out.update(seg)
    for m_name, i_name in zip(OCCUPANT_MASSES, OCCUPANT_INERTIAS):
        out[i_name] = seg[m_name] * lam**2
    for n in OCCUPANT_LENGTHS:
        out[n] = lam
    for n in OCCUPANT_FRICTION:
        if n == "Tmax1" and not ref.head:
            continue  # the headless model has no neck: its neck friction is not a field to change
        out[n] = mu * lam**2
    if np.ndim(lam) == 0 and np.ndim(mu) == 0:
        out = {k: float(v) for k, v in out.items()}
    return out


def check_fits_seat(p: Params) -> Params:
    """Check that the occupant fits the (unscaled) seat.

    The upper-back contact k1 sits at (lk - lm) from the hip along the torso, which must lie on the
    torso (below the neck, l23).

    Parameters
    ----------
    p : Params
        The model.

    Returns
    -------
    Params
        ``p`` itself, validated.

    Raises
    ------
    ParameterError
        If lk - lm >= l23 (the contact would be above the torso).
    """
    reach = p.lk - p.lm
    if not reach < p.l23:
        raise ParameterError(f"l23 = {p.l23:.6g} [m] is not allowed for this seat: the torso must reach the "
                             f"seat-back contact k1 at lk - lm = {reach:.6g} m from the hip (a taller occupant)")
    return p.validate()


def scale_occupant(ref: Params, ref_size: OccupantSize, stature: float, mass: float, sex=None) -> Params:
    """``ref`` with its occupant scaled to a stature and body mass; the seat unchanged.

    At the reference's stature and mass (and ``sex`` None) the result equals ``ref`` exactly.

    Parameters
    ----------
    ref : Params
        The reference model.
    ref_size : OccupantSize
        The reference occupant's stature and mass.
    stature : float
        Target stature [m].
    mass : float
        Target body mass [kg].
    sex : str or None
        None keeps the reference's mass fractions; ``female``/``male`` uses :data:`SEGMENT_FRACTIONS`.

    Returns
    -------
    Params

    Raises
    ------
    ParameterError
        A stature or mass out of range, or an occupant too small for the seat.
    """
    stature = check_range("stature", stature, "m", 0.5, 2.5)
    mass = check_range("mass", mass, "kg", 10.0, 300.0)
    fac = occupant_factors(ref, ref_size, stature, mass, sex)
    return check_fits_seat(dataclasses.replace(ref, **{n: getattr(ref, n) * f for n, f in fac.items()}))


def scale_all(p: Params, mass_factor: float, length_factor: float) -> Params:
    """Scale every numeric field by ``mass_factor^a * length_factor^b``, a and b its dimension.

    The exponents (a, b) come from :data:`FIELD_ROLES`; occupant and seat are scaled alike (the
    dimensional-analysis check: frequencies scale by sqrt(1 / length_factor) when stiffness scales as mass/length).

    Parameters
    ----------
    p : Params
        The model.
    mass_factor : float
        Factor on every mass [-].
    length_factor : float
        Factor on every length [-].

    Returns
    -------
    Params
    """
    changes = {}
    for name, (_role, a, b) in FIELD_ROLES.items():
        if a is None:
            continue
        v = getattr(p, name)
        if isinstance(v, float) and math.isnan(v):
            continue
        changes[name] = v * mass_factor**a * length_factor**b
    return dataclasses.replace(p, **changes).validate()


def _column(field_name: str, head: bool) -> str:
    """The generated-vector column of an occupant field."""
    return {"Tmax1": "Tm1", "Tmax2": "Tm2", "Tmax3": "Tm3", "foot_length": "lf"}.get(field_name, field_name)


def scale_vectors(ref: Params, ref_size: OccupantSize, P: np.ndarray, stature, mass, sex=None) -> np.ndarray:
    """Scale the occupant columns of generated-code parameter vectors (batched :func:`scale_occupant`).

    Parameters
    ----------
    ref : Params
        The reference model whose occupant values the occupant columns of ``P`` hold.
    ref_size : OccupantSize
        Stature and mass of the reference occupant.
    P : numpy.ndarray, shape (N, n_params)
        Parameter vectors of the generated code.
    stature : float or array_like, shape (N,)
        Stature of each occupant [m], 0.5 to 2.5.
    mass : float or array_like, shape (N,)
        Body mass of each occupant [kg], 10 to 300.
    sex : str, optional
        ``"male"`` or ``"female"`` (the segment proportions); the reference's if omitted.

    Returns
    -------
    numpy.ndarray, shape (N, n_params)
        A new array; ``P`` is not changed.

    Raises
    ------
    ParameterError
        If a stature or mass is outside its range.
    """
    from seatdyn.model.linear import generated_module

    names = generated_module(ref.head).PARAM_NAMES
    P = np.array(P, dtype=float, copy=True)
    stature = np.broadcast_to(np.asarray(stature, dtype=float), P.shape[:1])
    mass = np.broadcast_to(np.asarray(mass, dtype=float), P.shape[:1])
    for what, v, unit, lo, hi in (("stature", stature, "m", 0.5, 2.5), ("mass", mass, "kg", 10.0, 300.0)):
        bad = ~(np.isfinite(v) & (v >= lo) & (v <= hi))
        if bad.any():
            check_range(what, float(v[np.flatnonzero(bad)[0]]), unit, lo, hi)
    fac = occupant_factors(ref, ref_size, stature, mass, sex)
    for n, f in fac.items():
        P[:, names.index(_column(n, ref.head))] *= f
    reach = ref.lk - ref.lm
    l23 = P[:, names.index("l23")]
    if np.any(l23 <= reach):
        i = int(np.flatnonzero(l23 <= reach)[0])
        raise ParameterError(f"stature = {stature[i]:.6g} [m] is not allowed for this seat: the torso "
                             f"(l23 = {l23[i]:.6g} m) must reach the seat-back contact k1 at lk - lm = {reach:.6g} m")
    return P


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return repr(float(v))


def occupant_preset_text(ref_name: str, ref: Params, ref_size: OccupantSize, stature: float, mass: float,
                         sex=None, description: str = "", source: str = "") -> str:
    """TOML text of a preset that extends ``ref_name`` with the scaled occupant fields.

    Parameters
    ----------
    ref_name : str
        The preset extended.
    ref : Params
        Its model.
    ref_size : OccupantSize
        Its occupant's size.
    stature : float
        Target stature [m].
    mass : float
        Target body mass [kg].
    sex : str or None
        Segment mass fractions (None: the reference's).
    description : str
        ``[meta] description``.
    source : str
        Source of the stature and mass (``[sources]``).

    Returns
    -------
    str
    """
    p = scale_occupant(ref, ref_size, stature, mass, sex)
    fac = occupant_factors(ref, ref_size, stature, mass, sex)
    rule = (f"SEGMENT_FRACTIONS[{sex!r}]: " + SEGMENT_FRACTIONS[sex][1]) if sex else "the reference's mass fractions"
    lam, mu = stature / ref_size.stature, mass / ref_size.mass
    desc = description or (f"{ref_name} with its occupant scaled to {stature:g} m, {mass:g} kg (seat unchanged)")
    lines = ["# written by seatdyn occupant (seatdyn.model.occupant.scale_occupant)", "[meta]",
             f"description = {_toml(desc)}", f"extends = {_toml(ref_name)}",
             f"occupant_stature = {_toml(stature)}", f"occupant_mass = {_toml(mass)}"]
    if sex or ref_size.sex:
        lines.append(f"occupant_sex = {_toml(sex or ref_size.sex)}")
    lines += ["", "[values]"]
    for n in fac:
        lines.append(f"{n} = {_toml(getattr(p, n))}")
    lines += ["", "[sources]",
              f"occupant_stature = {_toml(source or 'given to seatdyn occupant')}",
              f"occupant_mass = {_toml(source or 'given to seatdyn occupant')}"]
    if sex or ref_size.sex:
        lines.append(f"occupant_sex = {_toml(source or 'given to seatdyn occupant')}")
    for n in OCCUPANT_MASSES:
        lines.append(f"{n} = {_toml(f'{ref_name} scaled: body mass {mass:g} kg x {rule}')}")
    for n in OCCUPANT_INERTIAS:
        lines.append(f"{n} = {_toml(f'{ref_name} scaled: segment mass ratio x (stature ratio {lam:.6g})^2')}")
    for n in OCCUPANT_LENGTHS:
        lines.append(f"{n} = {_toml(f'{ref_name} scaled: stature ratio {lam:.6g}')}")
    for n in OCCUPANT_FRICTION:
        why = f"{ref_name} scaled: mass ratio x stature ratio^2 = {mu * lam**2:.6g} (dynamic similarity)"
        lines.append(f"{n} = {_toml(why)}")
    return "\n".join(lines) + "\n"
