"""What a session does with files and with the gravity/occupant options (a part of the page).

:class:`SessionActions` is a base of :class:`seatdyn.explorer.app.Explorer`: loading a floor PSD,
an upload or a measured FRF; saving and downloading the state as a TOML preset (with its
``[gravity]``/``[foam.*]`` tables and the scaled occupant) and the FRF as CSV or PNG; taking new
gravity options, a force-deflection law or an occupant scaling.  It uses the session's state
(``base``, ``changes``, ``grav`` ...) and its ``_guard``/``info``/``request_update``.
"""
from __future__ import annotations

import io
import os
from dataclasses import replace

from seatdyn.explorer import model as M

from seatdyn.explorer import files as F
from seatdyn.explorer import settled as S

__all__ = ["SessionActions"]


class SessionActions:
    """File and option actions of a session (mixed into :class:`~seatdyn.explorer.app.Explorer`)."""

    def set_gravity(self, state=None) -> None:
        """Take the gravity options the controls show (or ``state``); bad values keep the old ones.

        Parameters
        ----------
        state : GravityState, optional
        """
        if state is None:
            ok, state = self._guard(self.options.state, self.grav)
            if ok:
                ok, _ = self._guard(S.settings, self.base_name, state)
            if not ok:
                self.later(self.options.show, self.grav, self.base_laws)
                return
        self.grav = state
        self.clear()
        self.options._show_laws(state, self.base_laws)
        self.request_update()

    def set_law(self, spring: str, table) -> None:
        """Give ``spring`` a force-deflection law (a TOML law table; None: its linear constant).

        Parameters
        ----------
        spring : str
        table : dict or None
        """
        laws = dict(self.grav.laws)
        if table is None and spring in self.base_laws:  # back to the spring's constant, over the preset's law
            table = {"law": "linear", "k": float(getattr(self.params, spring))}
        if table is None:
            laws.pop(spring, None)
        else:
            laws[spring] = table
        self.set_gravity(replace(self.grav, laws=laws))

    def scale_occupant(self, stature, mass, sex="", ref_stature="", ref_mass="") -> None:
        """Scale the base preset's occupant as ``seatdyn occupant`` does; the values become changes.

        Parameters
        ----------
        stature, mass : str
            Stature [m] and body mass [kg] as typed.
        sex : str
            '' (the reference's mass fractions), 'female' or 'male'.
        ref_stature, ref_mass : str
            The reference's stature [m] and mass [kg] when the preset does not give them.
        """
        ok, res = self._guard(S.scaled_occupant, self.base, self.base_name, stature, mass, sex, ref_stature,
                              ref_mass)
        if not ok:
            return
        changes = dict(self.changes)
        # the head's fields of a headless model are not on the page and not allowed as values (no effect)
        res["values"] = {n: v for n, v in res["values"].items() if n in self.rows}
        for n, v in res["values"].items():
            if v == getattr(self.base, n):
                changes.pop(n, None)
            else:
                changes[n] = v
        ok, _ = self._guard(M.build, self.base, changes)
        if not ok:
            return
        self.changes, self.occupant = changes, res
        ref = res["reference"]
        self.options.scaled.object = (f"<small class='sd-scaled-text'>occupant scaled to {res['stature']:g} m, "
                                      f"{res['mass']:g} kg (stature x {res['stature'] / ref.stature:.4f}, mass x "
                                      f"{res['mass'] / ref.mass:.4f})</small>")
        self.clear()
        self.request_update()

    def load_psd(self, path: str) -> None:
        """Read a floor PSD CSV for the SEAT value (``seatdyn comfort --floor-psd``).

        Parameters
        ----------
        path : str
        """
        ok, floor = self._guard(M.read_floor_psd, path)
        if ok:
            from seatdyn.explorer import seat_worker

            seat_worker.start()  # the SEAT process starts and warms up now, not at the first release
            self.floor = floor
            self.info(f"floor PSD {os.path.basename(path)} loaded")
            self.request_update()

    def on_upload(self, event, then) -> None:
        """Keep an uploaded file in the session's folder and pass its path to ``then``.

        Parameters
        ----------
        event : param event of a FileInput
        then : callable
            ``then(path)``.
        """
        up = event.obj
        if not up.value:
            return
        path = os.path.join(self._tmp, os.path.basename(up.filename or "upload"))
        from seatdyn.io.atomic import atomic_write

        with atomic_write(path, "wb", force=True, what="uploaded file") as fh:  # a re-upload replaces it
            fh.write(up.value)
        then(path)

    def load_measured(self, path: str) -> None:
        """Overlay a measured FRF (CSV or UFF 58) on the FRF plots.

        Parameters
        ----------
        path : str
        """
        ok, m = self._guard(F.read_measured_frf, path, None)
        if ok:
            self.measured = m
            self.later(self._show_measured, m)

    def _show_measured(self, m):
        self.views.show_measured(m)
        resp = self.sidebar.responses
        if m["response"] not in resp.value and m["response"] in resp.options:
            resp.value = [*resp.value, m["response"]]
        self.info(f"measured FRF {m['source']} ({m['response']}) overlaid")

    def _preset_args(self):
        extra = S.gravity_tables(self.grav_base, self.grav, self.base_laws)
        occ = self.occupant
        meta, sources = {}, {}
        if occ is not None:
            meta = {"occupant_stature": occ["stature"], "occupant_mass": occ["mass"]}
            if occ["sex"]:
                meta["occupant_sex"] = occ["sex"]
            why = (f"{M.SOURCE_TEXT}: {self.base_name} occupant scaled to {occ['stature']:g} m, {occ['mass']:g} kg "
                   "(seatdyn.model.occupant.scale_occupant)")
            sources = {n: why for n in occ["values"]}
            sources.update({k: why for k in meta})
        return dict(tables=extra, meta=meta, sources=sources)

    def save(self, path: str, force: bool = False) -> None:
        """Save the state as a TOML preset extending the base (refused over a file unless ``force``).

        Parameters
        ----------
        path : str
        force : bool
        """
        ok, out = self._guard(F.save_preset, path, self.base_name, self.changes, force=force, **self._preset_args())
        if ok:
            self.info(f"wrote {out}")

    def toml_file(self):
        """The TOML preset of the state, for the download button.

        Returns
        -------
        io.StringIO
        """
        return io.StringIO(F.preset_text(self.base_name, self.changes, **self._preset_args()))

    def csv_file(self):
        """The FRF of the chosen responses as CSV, for the download button.

        Returns
        -------
        io.StringIO
        """
        return io.StringIO(F.frf_csv_text(self.an, list(self.sidebar.responses.value),
                                          comment=f"seatdyn explore {self.base_name}"))

    def png_file(self):
        """The FRF plot as PNG, for the download button.

        Returns
        -------
        io.BytesIO
        """
        return io.BytesIO(F.frf_png_bytes(self.an, list(self.sidebar.responses.value),
                                          f"{self.base_name} (explorer)", baseline=self.base_an))
