"""Mode tracking by mass-weighted MAC against the base model, and the paper's mode numbers (Tables 4-9).

See :mod:`seatdyn.studies.core` for the rules; docs/develop.md states the mode-numbering rule.
"""
from __future__ import annotations


import functools

import numpy as np

from seatdyn.analysis.batch import linear_batch, mac_cross
from seatdyn.constants import RIGID_HZ
from seatdyn.model.params import Params, load_preset

#: a tracking step whose smallest assigned MAC is below this is flagged
MAC_FLAG = 0.8
#: the study baseline of Sec. 4 whose modes the paper numbers in Tables 4-9
PAPER_BASELINE_PRESET = "mannequin-headless-baseline"
#: paper numbers of that baseline's modes in ascending frequency order (Table 4, k2 = 12 k1)
PAPER_NUMBERS_OF_BASELINE = (2, 3, 4, 6, 5, 7)
#: the paper's number of the rigid-body mode (Table 4, k2 = 0)
PAPER_RIGID_NUMBER = 1


def _assign(mm: np.ndarray, rigid: np.ndarray):
    """Optimal one-to-one assignment of each point's modes to reference modes by MAC.

    mm : (N, m, m_ref) MAC;  rigid : (N, m) bool (rows not assigned).
    Returns ref index (N, m) (-1 for rigid) and the assigned MAC (nan for rigid).
    """
    N, m, m_ref = mm.shape
    best = np.argmax(mm, axis=2)
    ref = best.copy()
    unique = np.all(np.sort(best, axis=1) == np.arange(m)[None, :], axis=1) if m == m_ref else np.zeros(N, bool)
    redo = np.flatnonzero(~unique | rigid.any(axis=1))
    if redo.size:  # SciPy only when the best matches collide (keeps it off the `modes` path otherwise)
        from scipy.optimize import linear_sum_assignment
    for i in redo:
        rows = np.flatnonzero(~rigid[i])
        r, c = linear_sum_assignment(-mm[i][rows])
        ref[i] = -1
        ref[i, rows[r]] = c
    ref[rigid] = -1
    got = np.where(ref >= 0, np.take_along_axis(mm, np.clip(ref, 0, None)[..., None], axis=2)[..., 0], np.nan)
    return ref, got


# ---- the paper's mode numbers --------------------------------------------------------------------
def _modes_of(p: Params):
    batch = linear_batch([p])
    fr, phi = batch.undamped_modes()
    return fr[0], phi[0], batch.M[0]


@functools.lru_cache(maxsize=1)
def _reference_modes():
    """The Sec. 4 baseline's nominal modes (a built-in preset: read and analysed once per process)."""
    out = _modes_of(load_preset(PAPER_BASELINE_PRESET))
    for a in out:
        a.setflags(write=False)
    return out


def paper_numbering(base: Params, modes=None):
    """The paper's mode numbers (Tables 4-9) of ``base``'s modes in ascending frequency order.

    The Sec. 4 baseline (``PAPER_BASELINE_PRESET``) has ``PAPER_NUMBERS_OF_BASELINE``; another
    headless model's modes get the number of the Sec. 4 baseline mode they match by MAC
    (one-to-one); rigid-body modes get ``PAPER_RIGID_NUMBER``.  The 7-DOF model has none.

    Parameters
    ----------
    base : Params
        The model whose modes are numbered.
    modes : tuple (freq [Hz] (n,), shapes (n, n), M (n, n)), optional
        The modes to number instead of ``base``'s nominal linearization (e.g. the tangent model
        about a static equilibrium under gravity).

    Returns
    -------
    numbers : tuple of int (n_modes,), or () for the 7-DOF model
    mac_min : float
        smallest MAC of that matching (1.0 for the Sec. 4 baseline itself; nan if none)
    """
    if base.head:
        return (), float("nan")
    fr, phi, M = _modes_of(base) if modes is None else modes
    ref_fr, ref_phi, ref_M = _reference_modes()
    rigid = (fr < RIGID_HZ)[None]
    mm, _ = mac_cross(phi[None], ref_phi, 0.5 * (M + ref_M)[None])
    ref, got = _assign(mm, rigid)
    numbers = tuple(PAPER_RIGID_NUMBER if r < 0 else PAPER_NUMBERS_OF_BASELINE[r] for r in ref[0])
    finite = got[np.isfinite(got)]
    return numbers, float(finite.min()) if finite.size else float("nan")
