"""The explorer page: a Panel app on the Bokeh server (one :class:`Explorer` per browser session).

Layout: a sidebar of controls (:mod:`~seatdyn.explorer.controls`, :mod:`~seatdyn.explorer.options`)
and a main area of views (:mod:`~seatdyn.explorer.views`).  Every library call goes through the
adapters :mod:`seatdyn.explorer.model` and :mod:`seatdyn.explorer.settled`.

Computation runs in a worker thread (:data:`_WORKERS`) off the server's event loop; the
views are then updated in one document callback under ``pn.io.hold`` (one message to the
browser).  Stale results (a newer request came in while computing) are dropped.  The SEAT value
and map are computed meanwhile in a second process (:mod:`~seatdyn.explorer.seat_worker`) and
follow when they are ready.  Any error of the library
shows the CLI's one-line message at the top of the page; an unexpected one too (with its type),
and the server keeps serving.
"""
from __future__ import annotations

import asyncio
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from functools import partial

import panel as pn

from seatdyn.explorer import model as M
from seatdyn.explorer import seat_worker
from seatdyn.explorer import settled as S
from seatdyn.explorer import viewdata as V
from seatdyn.explorer.actions import SessionActions
from seatdyn.explorer.controls import Sidebar
from seatdyn.explorer.options import OptionsPanel
from seatdyn.explorer.server import set_nodelay
from seatdyn.explorer.views import Views
from seatdyn.explorer.widgets import TextView, fmt, html

__all__ = ["Explorer", "create_app"]

#: worker threads of the computations (all sessions; the machine has 2 cores)
_WORKERS = ThreadPoolExecutor(max_workers=2, thread_name_prefix="seatdyn-explore")


class Explorer(SessionActions):
    """One browser session's state and views (its file and option actions: :class:`SessionActions`).

    Parameters
    ----------
    preset : str
        Built-in preset name or TOML path the page starts with.
    """

    def __init__(self, preset: str = M.DEFAULT_PRESET):
        self.syncing = False
        self._gen = 0
        self._doc = pn.state.curdoc
        self._tmp = tempfile.mkdtemp(prefix="seatdyn-explore-")
        self.floor = None
        self.measured = None
        self.ods_freq = None
        self.occupant = None
        self.last_timing = {}
        self.msg = TextView(css_classes=["sd-message"], sizing_mode="stretch_width", margin=(0, 10))
        self.views = Views(self._doc, self._on_tap)
        self.views.mode_select.param.watch(lambda e: None if self.syncing else self.later(self._draw_mode), "value")
        self.options = OptionsPanel(self)
        self.sidebar = Sidebar(self, [self.options.gravity_card, self.options.occupant_card])
        self.main = self.views.layout(self.msg.pane)
        self.set_base(preset, first=True)
        if self._doc is not None:
            pn.state.onload(lambda: set_nodelay(self._doc))

    @property
    def rows(self) -> dict:
        """Parameter name -> :class:`~seatdyn.explorer.widgets.ParamRow` of the page."""
        return self.sidebar.rows

    # ------------------------------------------------------------------ messages
    def later(self, fn, *a) -> None:
        """Run ``fn(*a)`` in a document callback (raw Bokeh models change only under the document lock).

        Parameters
        ----------
        fn : callable
        *a
            Its arguments.
        """
        if self._doc is None:
            fn(*a)
        else:
            self._doc.add_next_tick_callback(partial(fn, *a))

    def _set_msg(self, text: str) -> None:
        self.msg.object = text

    def error(self, text: str) -> None:
        """Show ``text`` as the page's error line (red).

        Parameters
        ----------
        text : str
        """
        self.later(self._set_msg, f"<div class='sd-error' style='color:#b00020;font-family:monospace;'>"
                                  f"{html(text)}</div>")

    def info(self, text: str) -> None:
        """Show ``text`` as the page's information line (green).

        Parameters
        ----------
        text : str
        """
        self.later(self._set_msg, f"<div class='sd-info' style='color:#205020;font-family:monospace;'>"
                                  f"{html(text)}</div>")

    def clear(self) -> None:
        """Clear the page's message line."""
        self.later(self._set_msg, "")

    def _guard(self, fn, *a, **k):
        """Run ``fn``; a library error becomes the CLI's one-line message, anything else one line too."""
        try:
            return True, fn(*a, **k)
        except Exception as exc:  # noqa: BLE001  (nothing may crash the session)
            self._show_failure(exc)
            return False, None

    def _show_failure(self, exc):
        self.error(M.error_text(exc) if M.is_library_error(exc) else f"seatdyn: error: {type(exc).__name__}: {exc}")

    # ------------------------------------------------------------------ state changes
    def set_base(self, name: str, first: bool = False) -> None:
        """Start again from the preset ``name`` (a built-in name or a TOML path): nothing changed.

        Parameters
        ----------
        name : str
        first : bool
            The page is being built (the views are filled without a round trip).
        """
        if not name:
            self.error("seatdyn: error: give a preset name or a .toml path")
            return
        ok, p = self._guard(M.load_base, name)
        if not ok:
            return
        ok, gb = self._guard(S.base_gravity, name)  # its [gravity] / [foam.*] tables, as the CLI reads them
        if not ok:
            return
        grav, base_laws = gb
        ok, eq = self._guard(S.equilibrium, p, name, grav)
        if not ok:  # the preset's own settled posture fails: the page starts about the nominal one
            grav, eq = S.GravityState(on=False, g=grav.g, reading=grav.reading), None
        ok, base_an = self._guard(M.analyse, p, [], eq.linear if eq is not None else None)
        if not ok:
            return
        try:
            reference = S.reference_size(name)
        except Exception:  # noqa: BLE001  (a preset without its occupant's size: typed in the page)
            reference = None
        self.base_name, self.base, self.changes, self.params = name, p, {}, p
        self.base_an, self.base_eq, self.eq = base_an, eq, eq
        self.grav_base, self.grav, self.base_laws, self.occupant = grav, grav, base_laws, None
        self._grav_ok = grav
        self.syncing = True
        try:
            self.sidebar.show_base(name, p)
            self.options.show(grav, base_laws, reference)
        finally:
            self.syncing = False
        if first:  # the first views are built with the page (no empty figures, no round trip)
            self._gen += 1
            self._shown_gen = self._gen
            view = V.prepare(base_an, base_an, list(self.sidebar.responses.value), None, None,
                                 self._changed_text(), S.equilibrium_text(eq, grav))
            self._render_views(p, base_an, eq, view)
            return
        self.info(f"loaded {name}")
        self.request_update()

    def _changed_text(self) -> str:
        changed = ", ".join(f"{k} = {fmt(v)}" for k, v in M.ordered_changes(self.changes)) or "none"
        return f"changed from {self.base_name}: {changed}"

    def _parse_value(self, name: str, text: str):
        """Validate ``name = text`` as ``--set`` does; returns the stored value (float or bool)."""
        M.check_value(self.base, self.changes, name, text)
        if self.rows[name].spec.kind == "bool":
            return str(text).strip().lower() in ("true", "1", "yes")
        return float(str(text).strip())

    def set_value(self, name: str, text: str, source: str = "box") -> None:
        """Set parameter ``name`` from the text of its box or slider (in the parameter's unit).

        An invalid value shows the CLI's one-line message and the box returns to the value in use.

        Parameters
        ----------
        name : str
        text : str
        source : str
            ``box`` or ``slider`` (where the value came from).
        """
        self._t_event = time.perf_counter()
        ok, v = self._guard(self._parse_value, name, text)
        if not ok:  # the message stays; the box shows the value in use again
            row = self.rows[name]
            self.syncing = True
            try:
                row._shown = object()
                row.show(getattr(self.params, name))
            finally:
                self.syncing = False
            return
        if v == self.rows[name].spec.base:
            self.changes.pop(name, None)
        else:
            self.changes[name] = v
        self.clear()
        self.request_update()

    def reset_group(self, names, event=None) -> None:
        """Return the parameters ``names`` to the preset's values.

        Parameters
        ----------
        names : sequence of str
        event : optional
            The button's click event (unused).
        """
        for n in names:
            self.changes.pop(n, None)
        if self.occupant is not None and set(names) & set(self.occupant["values"]):
            self.occupant = None
        self.clear()
        self.request_update()

    # ------------------------------------------------------------------ computing
    def request_update(self) -> None:
        """Recompute in a worker thread; update the views when done (newest request wins).

        The computation is handed to the worker at once (not at the event loop's next turn, after
        Bokeh has answered the browser's message): the update's first milliseconds.
        """
        self._gen += 1
        set_nodelay(self._doc)  # the update goes out at once (no wait for the browser's delayed ACK)
        t_event, self._t_event = getattr(self, "_t_event", None) or time.perf_counter(), None
        state = (dict(self.changes), list(self.sidebar.responses.value), self.grav,
                 self.views.mode_select.value, self.ods_freq, self._changed_text())
        sb = self.sidebar
        seat = (self.floor, sb.weighting.value, sb.seat_response.value) if self.floor is not None else None
        t0 = time.perf_counter()
        job = _WORKERS.submit(self._work, state, self.base, self.base_name, self.base_an, self.base_eq, seat)
        pn.state.execute(partial(self._compute, self._gen, job, state[2], (t0, t_event)))

    @staticmethod
    def _work(state, base, base_name, base_an, base_eq, seat=None):
        """The model, analysis, equilibrium and view data of ``state`` (in the worker thread).

        With ``seat`` = (floor PSD, weighting, response), the model's SEAT value and map are handed to
        the SEAT process (:mod:`~seatdyn.explorer.seat_worker`) as soon as the model is known to have
        the views' equilibrium, and computed there meanwhile; the view data carry its future
        (``view["seat_future"]``).
        """
        changes, responses, grav, mode, ods_freq, changed = state
        p = M.build(base, changes)
        eq = S.equilibrium(p, base_name, grav)
        fut = None
        if seat is not None:  # only for a model the views can show (one without equilibrium would keep the
            fut = seat_worker.submit(p, *seat, base_name, grav if grav.on else None)  # process busy for nothing)
        an = M.analyse(p, responses, eq.linear if eq is not None else None)
        b_an = base_an
        if any(r not in b_an.frf for r in responses):
            b_an = M.analyse(base, responses, base_eq.linear if base_eq is not None else None)
        view = V.prepare(an, b_an, responses, mode, ods_freq, changed, S.equilibrium_text(eq, grav))
        view["seat_future"] = fut
        return p, an, eq, view

    async def _compute(self, gen, job, grav, times):
        t0, t_event = times
        try:
            p, an, eq, view = await asyncio.wrap_future(job)
        except Exception as exc:  # noqa: BLE001
            self._doc.add_next_tick_callback(partial(self._failed, exc, grav))
            return
        view["grav"] = grav
        t1 = time.perf_counter()
        if gen != self._gen:
            return
        self._doc.add_next_tick_callback(partial(self._render, gen, p, an, eq, view, (t0, t1, t_event)))
        if view["seat_future"] is not None:  # SEAT is being computed in its process: shown when it comes
            pn.state.execute(partial(self._await_seat, gen, view["seat_future"]))

    def _failed(self, exc, grav):
        """The CLI's message; gravity options that gave no equilibrium return to the last good ones."""
        self._show_failure(exc)
        good = getattr(self, "_grav_ok", self.grav_base)
        if grav == self.grav and grav != good:
            self.grav = good
            self.options.show(good, self.base_laws)

    def _render(self, gen, p, an, eq, view, times):
        if gen != self._gen:
            return
        self._shown_gen = gen  # the request whose views are on the page (SEAT follows it, see _render_seat)
        self._grav_ok = view["grav"]
        with pn.io.hold(self._doc):  # one patch to the browser: one layout pass there
            self._guard(self._render_views, p, an, eq, view)
            t2 = time.perf_counter()
            self.last_timing = {"compute_ms": 1e3 * (times[1] - times[0]), "render_ms": 1e3 * (t2 - times[1])}
            self.views.timing.object = (f"<small class='sd-timing-text'>server: compute "
                                        f"{self.last_timing['compute_ms']:.1f} ms (worker thread), views "
                                        f"{self.last_timing['render_ms']:.1f} ms; event to views "
                                        f"{1e3 * (t2 - times[2]):.1f} ms</small>")

    def _render_views(self, p, an, eq, view):
        self.params, self.an, self.eq, self.base_an = p, an, eq, view["base_an"]
        v = self.views
        self.syncing = True
        try:
            self.sidebar.show_values({name: getattr(p, name) for name in self.rows})
            v.render(view)
            if v.mode_select.options != view["mode_options"]:
                v.mode_select.options = view["mode_options"]
            if v.mode_select.value != view["mode"]:
                v.mode_select.value = view["mode"]
        finally:
            self.syncing = False

    def _draw_mode(self):
        if getattr(self, "an", None) is None or self.views.mode_select.value is None:
            return
        self._guard(lambda: self.views.show_mode(V.mode_data(self.an, self.views.mode_select.value)))

    def _on_tap(self, freq: float):
        self.ods_freq = freq
        if getattr(self, "an", None) is not None:
            self._guard(lambda: self.views.show_ods(V.ods_data(self.an, self.ods_freq)))

    async def _await_seat(self, gen, fut):
        """Show the SEAT value and map of request ``gen`` when its computation ends.

        About the nominal posture as ``seatdyn comfort``, or under the page's gravity options as
        ``seatdyn sensitivity --output seat --settled``.  A newer request cancels this one if it has
        not started (a settled map whose models fail to settle takes seconds: requests of older
        slider positions are dropped, not queued).
        """
        prev, self._seat_future = getattr(self, "_seat_future", None), fut
        if prev is not None and prev is not fut:
            prev.cancel()
        try:
            sv, mp = await asyncio.wrap_future(fut)
        except asyncio.CancelledError:
            return
        except Exception as exc:  # noqa: BLE001
            current = gen in (self._gen, getattr(self, "_shown_gen", None))
            if seat_worker.broken(fut) and current:  # the process died: again, in a thread
                self.request_update()
            elif current:
                self._doc.add_next_tick_callback(partial(self._show_failure, exc))
            return
        self._doc.add_next_tick_callback(partial(self._render_seat, gen, sv, mp, V.seat_note(sv, mp)))

    def _render_seat(self, gen, sv, mp, note):
        """Show SEAT of request ``gen`` if its views are the ones on the page.

        Not only the newest request: when a newer one fails (its error shown, the page keeping the
        last good state), or while it is still computing, the SEAT of the views on display is the one
        to show; a SEAT of a state that is not on the page is never shown.
        """
        if gen == getattr(self, "_shown_gen", None):
            with pn.io.hold(self._doc):  # value, map and its colour scale in one message (one repaint)
                self._guard(self.views.show_seat, sv, mp, note)

    def view(self):
        """The whole page: sidebar and main area.

        Returns
        -------
        panel.Row
        """
        return pn.Row(self.sidebar.layout, self.main, sizing_mode="stretch_both")


def create_app(preset: str = M.DEFAULT_PRESET):
    """The page of one session.

    Parameters
    ----------
    preset : str
        Built-in preset name or TOML path.

    Returns
    -------
    panel.Row
    """
    return Explorer(preset).view()
