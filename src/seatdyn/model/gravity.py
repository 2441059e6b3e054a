"""Gravity settings from a preset's TOML chain and from options.

A preset file may carry, besides ``[meta]``, ``[values]`` and ``[sources]``::

    [gravity]
    g = 9.80665              # m/s^2
    reading = "settled"      # or "preloaded"
    neck_stiffness = 0.0     # N m/rad (7-DOF model only)
    settled = true           # commands work about the equilibrium as if --settled were given
    free_posture = {zeta = 0.115}   # settled reading: unloaded geometry (m, deg); default the nominal one

    [foam.k3]                # a force-deflection law for spring k3 (any of k1-k5, ks)
    law = "exponential"
    a = 120.0                # N
    b = 45.0                 # 1/m

    [foam.k4]
    file = "k4_indentation.csv"   # a static test, relative to this file

Settings of an extending file override those of the preset it extends; options override both.
"""
from __future__ import annotations

import os

from seatdyn.errors import ParameterError
from seatdyn.model.law_files import law_from_table, load_law
from seatdyn.model.presets import _read_toml
from seatdyn.model.element_model import STANDARD_GRAVITY, GravitySettings

__all__ = ["preset_gravity", "gravity_settings", "GRAVITY_KEYS"]

GRAVITY_KEYS = ("g", "reading", "neck_stiffness", "settled", "free_posture")


def preset_gravity(name_or_path: str, depth: int = 0):
    """The ``[gravity]`` and ``[foam.*]`` settings of a preset, following its ``extends`` chain.

    Parameters
    ----------
    name_or_path : str
        Built-in preset name or a TOML file.
    depth : int
        Depth in the ``extends`` chain (internal; refused beyond 10).

    Returns
    -------
    gravity : dict
        The merged ``[gravity]`` table (keys of ``GRAVITY_KEYS``; an extending file overrides).
    laws : dict
        Spring name -> :class:`seatdyn.model.laws.Law` from the ``[foam.*]`` tables (files
        relative to the preset that names them).

    Raises
    ------
    ParameterError
        An unknown or unreadable preset, invalid TOML, an ``extends`` cycle, an unknown
        ``[gravity]`` key or a bad ``[foam.*]`` table.
    """
    if depth > 10:
        raise ParameterError(f"preset {name_or_path!r}: 'extends' chain longer than 10 (a cycle?)")
    data, folder = _read_toml(name_or_path)
    grav, laws = {}, {}
    parent = data.get("meta", {}).get("extends")
    if parent:
        if folder and not os.path.isabs(parent) and parent.endswith(".toml"):
            parent = os.path.join(folder, parent)
        grav, laws = preset_gravity(parent, depth + 1)
    own = data.get("gravity", {})
    if not isinstance(own, dict):
        raise ParameterError(f"preset {name_or_path!r}: [gravity] must be a table")
    bad = set(own) - set(GRAVITY_KEYS)
    if bad:
        raise ParameterError(f"preset {name_or_path!r}: unknown key(s) {', '.join(sorted(bad))} in [gravity]; "
                             f"allowed: {', '.join(GRAVITY_KEYS)}")
    grav = {**grav, **own}
    foam = data.get("foam", {})
    if not isinstance(foam, dict):
        raise ParameterError(f"preset {name_or_path!r}: [foam] must hold tables such as [foam.k3]")
    for spring, table in foam.items():
        if not isinstance(table, dict):
            raise ParameterError(f"preset {name_or_path!r}: foam.{spring} must be a table ([foam.{spring}])")
        laws[spring] = law_from_table(spring, table, f"preset {name_or_path!r} [foam.{spring}]", folder)
    return grav, laws


def gravity_settings(preset: str | None = None, *, gravity=None, reading=None, foam=(), neck_stiffness=None):
    """The gravity settings from a preset's ``[gravity]``/``[foam.*]`` tables and the options.

    Options override the preset's settings.

    Parameters
    ----------
    preset : str, optional
        Built-in preset name or a TOML file (None: no preset settings).
    gravity : float, optional
        Gravitational acceleration [m/s^2] (default: the preset's ``g``, else 9.80665).
    reading : str, optional
        ``"preloaded"`` or ``"settled"`` (default: the preset's, else settled).
    foam : sequence of (str, str)
        (spring, file) pairs (``--foam k3=foam.csv``): a static-test CSV or a TOML law file.
    neck_stiffness : float, optional
        Neck torsion stiffness [N m/rad] of the 7-DOF model (default: the preset's, else 0).

    Returns
    -------
    settings : GravitySettings
    settled : bool
        The preset's ``[gravity] settled`` flag (False without one): commands then work about the
        equilibrium as if ``--settled`` were given.

    Raises
    ------
    ParameterError
        A bad preset table, law file or value.
    """
    grav, laws = preset_gravity(preset) if preset else ({}, {})
    for spring, path in foam:
        laws[spring] = load_law(spring, path)
    g = grav.get("g", STANDARD_GRAVITY) if gravity is None else gravity
    rd = grav.get("reading", "settled") if reading is None else reading
    kn = grav.get("neck_stiffness", 0.0) if neck_stiffness is None else neck_stiffness
    settled = grav.get("settled", False)
    if not isinstance(settled, bool):
        raise ParameterError(f"preset {preset!r}: [gravity] settled = {settled!r} must be true or false")
    free = grav.get("free_posture", {})
    if not isinstance(free, dict):
        raise ParameterError(f"preset {preset!r}: [gravity] free_posture must be a table such as {{zeta = 0.115}}")
    return GravitySettings(gravity=g, reading=rd, laws=laws, neck_stiffness=kn, free_posture=free), settled
