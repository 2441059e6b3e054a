"""Preset files: the built-in parameter sets (``model/presets/*.toml``) and TOML files that extend them.

A preset file::

    [meta]
    description = "one line"
    extends = "mannequin"          # optional: a built-in preset name or a TOML path
    [values]
    k1 = 23059.0
    [sources]
    k1 = "Table 1"

A file that ``extends`` another applies its ``[values]`` through the one parameter-change rule
(:func:`seatdyn.model.changes.change`); a base preset (no ``extends``) names every field.  A
relative ``extends`` path is relative to the file that names it; ``[gravity]`` and ``[foam.*]``
are read by :mod:`seatdyn.model.statics`.  Each parameter keeps the source it is credited to.
"""
from __future__ import annotations

import os
import copy
import functools
import tomllib
from importlib import resources

from seatdyn.errors import ParameterError
from seatdyn.model.params import _INVARIANTS, ALIASES, FIELDS, Params, check_name
from seatdyn.model.changes import _apply, _coerce, changed_sources

__all__ = ["list_presets", "load_preset", "preset_sources"]


def _builtin_dir():
    return resources.files("seatdyn.model") / "presets"


def list_presets() -> dict:
    """Built-in preset names -> one-line description.

    Returns
    -------
    dict
        Built-in preset name -> its ``[meta] description``, sorted by name.
    """
    out = {}
    for entry in sorted(_builtin_dir().iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".toml"):
            meta = tomllib.loads(entry.read_text(encoding="utf-8")).get("meta", {})
            out[entry.name[:-5]] = meta.get("description", "")
    return out


def _is_path(name_or_path: str) -> bool:
    return name_or_path.endswith(".toml") or os.sep in name_or_path or "/" in name_or_path


@functools.lru_cache(maxsize=64)
def _parse(raw: bytes) -> dict:
    """The TOML of a preset file's bytes, parsed once per content.

    The file itself is read every time, so an edited file is never stale; :func:`_read_toml` hands
    out copies.
    """
    return tomllib.loads(raw.decode("utf-8"))


def _read_toml(name_or_path: str):
    """(TOML table, folder of the file or None) of a built-in preset name or a .toml path.

    A missing, unknown, non-UTF-8 or invalid file is a one-line ``ParameterError``.
    """
    if not isinstance(name_or_path, str) or not name_or_path:
        raise ParameterError(f"preset = {name_or_path!r} is not allowed: a built-in preset name or a .toml path")
    if _is_path(name_or_path):
        if not os.path.isfile(name_or_path):
            raise ParameterError(f"preset file {name_or_path!r} does not exist")
        with open(name_or_path, "rb") as fh:
            raw = fh.read()
        folder = os.path.dirname(os.path.abspath(name_or_path))
    else:
        entry = _builtin_dir() / f"{name_or_path}.toml"
        if not entry.is_file():  # list the presets (reading every file) only to explain the error
            raise ParameterError(f"unknown preset {name_or_path!r}; valid presets: {', '.join(list_presets())}, "
                                 "or a .toml path")
        raw, folder = entry.read_bytes(), None
    try:
        return copy.deepcopy(_parse(raw)), folder
    except UnicodeDecodeError as exc:
        raise ParameterError(f"preset file {name_or_path!r}: not UTF-8 text (byte {exc.start}); TOML files "
                             "are UTF-8") from None
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"preset file {name_or_path!r}: invalid TOML ({str(exc).splitlines()[0]})") from None
    except RecursionError:
        raise ParameterError(f"preset file {name_or_path!r}: invalid TOML (nested too deeply)") from None
_META_KEYS = ("description", "extends", "source", "occupant_size", "occupant_stature", "occupant_mass",
              "occupant_sex")
#: [meta] keys that hold numbers (the occupant's size of a scaled preset, seatdyn.model.occupant), with units
_META_NUMBERS = {"occupant_stature": "m", "occupant_mass": "kg"}
_MAX_EXTENDS = 10


def _table(data: dict, name: str, where: str) -> dict:
    t = data.get(name, {})
    if not isinstance(t, dict):
        raise ParameterError(f"preset {where!r}: [{name}] must be a table, not {type(t).__name__} {t!r}")
    return t


def _check_file(data: dict, where: str):
    # [gravity] and [foam.*] are read by seatdyn.model.statics (gravity, settling, force laws)
    unknown_sections = set(data) - {"meta", "values", "sources", "gravity", "foam"}
    if unknown_sections:
        raise ParameterError(f"preset {where!r}: unknown section(s) {', '.join(sorted(unknown_sections))}; "
                             "allowed: meta, values, sources, gravity, foam")
    meta, values, sources = (_table(data, n, where) for n in ("meta", "values", "sources"))
    for key, v in meta.items():
        if key not in _META_KEYS:
            raise ParameterError(f"preset {where!r}: unknown [meta] key {key!r}; allowed: {', '.join(_META_KEYS)}")
        if key in _META_NUMBERS:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ParameterError(f"preset {where!r}: [meta] {key} = {v!r} must be a number "
                                     f"[{_META_NUMBERS[key]}]")
        elif not isinstance(v, str):
            raise ParameterError(f"preset {where!r}: [meta] {key} = {v!r} must be a string")
    for key in values:
        check_name(key, f"preset {where!r}: ")
    for key, v in sources.items():
        if key not in _META_NUMBERS and key != "occupant_sex":  # a source may cite the occupant's size too
            check_name(key, f"preset {where!r}: ", "[sources] name")
        if not isinstance(v, str):
            raise ParameterError(f"preset {where!r}: [sources] {key} = {v!r} must be a string")
    return meta, values, sources


def _load(name_or_path: str, depth: int = 0):
    if depth > _MAX_EXTENDS:
        raise ParameterError(f"preset {name_or_path!r}: 'extends' chain longer than {_MAX_EXTENDS} (a cycle?)")
    data, folder = _read_toml(name_or_path)
    meta, values, own = _check_file(data, name_or_path)
    label = os.path.basename(name_or_path) if folder else name_or_path
    parent = meta.get("extends")
    if parent:
        # a relative path is relative to the file that names it
        if folder and _is_path(parent) and not os.path.isabs(parent):
            parent = os.path.join(folder, parent)
        base, base_sources = _load(parent, depth + 1)
        p = _apply(base, dict(values))
        sources = changed_sources(base_sources, list(values), how=label)
        for key in values:  # the file's own [sources] entry, else the file itself
            target = ALIASES.get(key, key)
            sources[target] = own.get(key) or own.get(target) or f"{label}"
        return p, _derived_sources(sources)
    missing = [f for f in FIELDS if f not in values]
    if missing:
        raise ParameterError(f"preset {name_or_path!r} does not extend another and lacks {', '.join(missing)}")
    for k in ALIASES:
        if k in values:
            raise ParameterError(f"preset {name_or_path!r}: give Tmax1..3 in a base preset, not {k}")
    kw = {k: _coerce(k, v) for k, v in values.items()}
    sources = {k: own.get(k) or label for k in FIELDS}
    return Params(**kw), _derived_sources(sources)


def _derived_sources(sources: dict) -> dict:
    """Invariants left to the springs (nan in a file) are credited to the computation."""
    out = dict(sources)
    for k in _INVARIANTS:
        if str(out.get(k, "")).startswith("nan"):
            out[k] = "computed from the cushion springs k3, k4, c3, c4, la, lb (Eq. 14)"
    return out


def load_preset(name_or_path: str) -> Params:
    """Load a built-in preset by name, or a TOML file (which may ``extends`` another).

    Parameters
    ----------
    name_or_path : str
        Preset name (see :func:`list_presets`) or path of a TOML file.

    Returns
    -------
    Params
        Validated.

    Raises
    ------
    ParameterError
        If the preset does not exist or a value in it is not allowed.

    Examples
    --------
    >>> from seatdyn import load_preset
    >>> p = load_preset("mannequin-headless-baseline")
    >>> p.n_dof, round(p.k2 / p.k1)
    (6, 12)
    """
    p, _ = _load(name_or_path)
    return p.validate()


def preset_sources(name_or_path: str) -> dict:
    """Where each parameter of a preset comes from.

    Parameters
    ----------
    name_or_path : str
        Preset name or path of a TOML file.

    Returns
    -------
    dict
        Parameter name -> source text (inherited sources included).
    """
    return _load(name_or_path)[1]
