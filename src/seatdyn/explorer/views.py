"""The explorer's views: Bokeh figures and texts, the data they show, and updating them in place.

:class:`Views` builds the figures once per session (FRF magnitude and phase over the preset's
baseline, measured overlay, peaks, mode table, animated mode shape and ODS, SEAT value and map)
and afterwards only changes the data of their sources: the columns that changed, nothing else
(the frequency grid, the baseline and the nominal posture are sent once), so that one release
of a slider is one small message to the browser and one repaint there.  :func:`~seatdyn.explorer.viewdata.prepare`
builds the data of an update from an analysis; it touches no widget and runs in the worker
thread.

The browser animates the shapes by itself (no server traffic) and holds the animation while a
slider is dragged and for :data:`HOLD_MS` after its release or an Enter, so that the update of
the views does not wait behind animation frames.
"""
from __future__ import annotations

import numpy as np
import panel as pn
from bokeh.events import Tap
from bokeh.models import ColumnDataSource, CustomJS, LinearColorMapper, Range1d, Span
from bokeh.palettes import Viridis256
from bokeh.plotting import figure

from seatdyn.explorer import model as M
from seatdyn.explorer.widgets import FastText, html

__all__ = ["Views", "FRAMES", "INTERVAL_MS", "HOLD_MS"]

#: animation frames per cycle of the mode-shape and ODS views
FRAMES = 24
#: the browser animates the shapes by itself: every ``INTERVAL_MS`` the points move to
#: x0 + Re((dx + j dx90) e^{j t}) = x0 + cos t dx - sin t dx90 (and the same for z)
INTERVAL_MS = 70
#: animation held this long after a slider release or an Enter [ms] (the update comes first)
HOLD_MS = 400
_ANIMATE_JS = """
if (window.__sdAnim === undefined) {
  window.__sdAnim = {k: 0, on: true, hold: 0};
  const A = window.__sdAnim;
  document.addEventListener('pointerdown', () => { A.hold = Infinity; }, true);
  document.addEventListener('pointerup', () => { A.hold = performance.now() + %d; }, true);
  document.addEventListener('keydown', (ev) => { if (ev.key === 'Enter') A.hold = performance.now() + %d; }, true);
  setInterval(() => {
    if (!A.on || performance.now() < A.hold) return;
    A.k = (A.k + 1) %% %d;
    const t = 2 * Math.PI * A.k / %d;
    const c = Math.cos(t), s = Math.sin(t);
    for (const src of [a, b]) {
      const d = src.data;
      const n = d.x0.length;
      for (let i = 0; i < n; i++) {
        d.x[i] = d.x0[i] + c * d.dx[i] - s * d.dx90[i];
        d.z[i] = d.z0[i] + c * d.dz[i] - s * d.dz90[i];
      }
      src.change.emit();
    }
  }, %d);
}
""" % (HOLD_MS, HOLD_MS, FRAMES, FRAMES, INTERVAL_MS)

#: BokehJS re-writes every renderer's position stylesheet (``InlineStyleSheet.replace``) at every
#: paint, with the same text when nothing moved, and then reads the renderer's CSS variables
#: (``getComputedStyle``): each renderer of a repainted figure paid a style recalculation of the
#: page (~0.6-1 ms each, ~30 per update here).  Writing a stylesheet only when its text changes
#: leaves the same DOM and removes them.  Another BokehJS without this class: left as it is.
_STYLESHEET_JS = """
try {
  const P = Bokeh.require("core/dom").InlineStyleSheet.prototype;
  if (P._update && !P.__sdSameText) {
    const update = P._update;
    P._update = function (css) { if (this.el.textContent !== css) { update.call(this, css); } };
    P.__sdSameText = true;
  }
} catch (e) { /* not this BokehJS: nothing to tune */ }
"""

#: A slider press and release set ``cursor`` (noUiSlider) and ``user-select`` (BokehJS's slider) on
#: ``<body>``: inherited properties, so the style of the whole page (~2500 elements) was recalculated,
#: 10-17 ms of the browser's main thread at the release while the server computes (2 cores).  Here
#: neither is written: text selection during a drag is already prevented by noUiSlider (its
#: ``selectstart`` handler); the cursor follows the element under the pointer while dragging.
_SLIDER_JS = """
try {
  const W = Bokeh.Widgets;
  let p = W && W.Slider ? W.Slider.prototype.default_view.prototype : null;
  while (p && !Object.prototype.hasOwnProperty.call(p, "_toggle_user_select")) { p = Object.getPrototypeOf(p); }
  if (p && !p.__sdQuiet) { p._toggle_user_select = function () {}; p.__sdQuiet = true; }
  const st = document.body.style;
  const own = Object.getOwnPropertyDescriptor(st, "cursor");  // Chrome reports CSS properties as own values
  if (!(own && own.set)) {
    Object.defineProperty(st, "cursor", {configurable: true, get() { return ""; }, set(v) {}});
  }
} catch (e) { /* another BokehJS: left as it is */ }
"""

_SHAPE_COLS = ("x0", "z0", "dx", "dz", "dx90", "dz90", "x", "z")


def _set_columns(src: ColumnDataSource, data: dict, keep=()) -> None:
    """Replace the data of ``src``; when the columns ``keep`` are unchanged, send only the others."""
    old = src.data
    same = (set(old) == set(data) and all(len(old[k]) == len(data[k]) for k in data)
            and all(_equal(old[k], data[k]) for k in keep))
    if same and keep:
        rest = {k: _wire(v) for k, v in data.items() if k not in keep}
        if rest:
            src.data.update(rest)
    else:
        src.data = data


def _nice_ceil(v: float) -> float:
    """The smallest of 1, 2, 2.5, 5 x 10^k at or above ``v`` (> 0)."""
    if not v > 0:
        return 1.0
    k = np.floor(np.log10(v))
    for m in (1.0, 2.0, 2.5, 5.0, 10.0):
        if m * 10.0 ** k >= v * (1 - 1e-12):
            return float(m * 10.0 ** k)
    return float(10.0 ** (k + 1))


#: arrays of at least this many values go to the browser as binary buffers (float64, no text
#: conversion: Bokeh encodes a list element by element in Python, ~9 ms for the FRF curves of one
#: update); shorter ones (shape columns) as lists inside the JSON message
BINARY_MIN = 64


def _wire(v):
    """A column as it is sent: a float64 array (binary buffer) when long, else a list."""
    if isinstance(v, np.ndarray):
        return np.ascontiguousarray(v, dtype=float) if v.size >= BINARY_MIN else v.tolist()
    if isinstance(v, list) and v and isinstance(v[0], np.ndarray):
        return [_wire(a) for a in v]
    return v


def _equal(a, b) -> bool:
    if isinstance(a, np.ndarray) and isinstance(b, np.ndarray):
        return a.shape == b.shape and bool(np.array_equal(a, b, equal_nan=True))
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    try:
        return bool(a == b)
    except ValueError:
        return False


class Views:
    """Figures and texts of one session.

    Parameters
    ----------
    doc : bokeh.document.Document or None
        The session's document (the shape animation is attached to it).
    on_tap : callable
        ``on_tap(freq)`` with the frequency [Hz] clicked on the FRF magnitude.
    """

    def __init__(self, doc, on_tap):
        self._on_tap_cb = on_tap
        tools = "pan,wheel_zoom,box_zoom,reset,save,tap"
        # names: the benchmark (benchmarks/bench_explorer.py) checks in the browser that these changed
        self.src_cur = ColumnDataSource(dict(xs=[], ys=[], ph=[], color=[], label=[]), name="sd-src-frf")
        self.src_base = ColumnDataSource(dict(xs=[], ys=[], ph=[], color=[], label=[]))
        self.src_meas = ColumnDataSource(dict(f=[], mag=[], ph=[]))
        # fixed ranges set by the server with the data: auto ranges (DataRange1d) are computed in the
        # browser and sent back to the server after every update
        lo, hi = float(M.FRF_GRID[0]), float(M.FRF_GRID[1])
        fm = figure(height=300, sizing_mode="stretch_width", tools=tools, x_axis_label="f [Hz]",
                    x_range=Range1d(lo, hi), y_range=Range1d(0.0, 1.0),
                    y_axis_label="|H| [per m/s^2 of rail]", title="FRF magnitude (dashed: preset baseline)")
        fm.multi_line("xs", "ys", source=self.src_base, color="color", line_dash="dashed", alpha=0.6, line_width=1.5)
        fm.multi_line("xs", "ys", source=self.src_cur, color="color", line_width=2.2, legend_field="label")
        self.meas_glyphs = [fm.scatter("f", "mag", source=self.src_meas, color="black", size=3,
                                       legend_label="measured", visible=False)]
        fp = figure(height=220, sizing_mode="stretch_width", tools="pan,wheel_zoom,reset,save", x_range=fm.x_range,
                    y_range=Range1d(-180.0, 180.0),
                    x_axis_label="f [Hz]", y_axis_label="phase [deg]", title="FRF phase")
        fp.multi_line("xs", "ph", source=self.src_base, color="color", line_dash="dashed", alpha=0.6, line_width=1.5)
        fp.multi_line("xs", "ph", source=self.src_cur, color="color", line_width=2.2)
        self.meas_glyphs.append(fp.scatter("f", "ph", source=self.src_meas, color="black", size=3, visible=False))
        fm.legend.location = "top_right"
        self.meas_legend = [it for it in fm.legend.items if self.meas_glyphs[0] in it.renderers]
        for it in self.meas_legend:  # listed once a measured FRF is loaded
            it.visible = False
        self.ods_span = [Span(location=0, dimension="height", line_color="gray", line_dash="dotted", visible=False)
                         for _ in range(2)]
        fm.add_layout(self.ods_span[0])
        fp.add_layout(self.ods_span[1])
        fm.on_event(Tap, self._on_tap)
        self.fig_mag, self.fig_phase = fm, fp

        self.fig_mode, self.src_mode = self._shape_fig("mode shape", "sd-src-mode")
        self.fig_ods, self.src_ods = self._shape_fig("ODS", "sd-src-ods")
        self.ods_text = FastText("ods", css_classes=["sd-ods"], width=330, height=22)
        self.mode_text = FastText("mode", css_classes=["sd-mode"], width=330, height=22)
        self.animate = pn.widgets.Toggle(name="animate", value=True, width=100, css_classes=["sd-animate"])
        self.animate.jscallback(value="if (window.__sdAnim) { window.__sdAnim.on = cb_obj.active; }")
        if doc is not None:
            doc.js_on_event("document_ready", CustomJS(code=_STYLESHEET_JS))
            doc.js_on_event("document_ready", CustomJS(code=_SLIDER_JS))
            doc.js_on_event("document_ready", CustomJS(args={"a": self.src_mode, "b": self.src_ods},
                                                       code=_ANIMATE_JS))
        self.mode_select = pn.widgets.Select(name="mode", options={}, width=330, css_classes=["sd-mode-select"])

        self.peaks = FastText("peaks", css_classes=["sd-peaks"], sizing_mode="stretch_width", height=75)
        self.equilibrium = FastText("equilibrium", css_classes=["sd-equilibrium"], sizing_mode="stretch_width",
                                    height=22)
        self.table = FastText("table", css_classes=["sd-modes"], width=480, height=260)
        self.seat_text = FastText("seat", "<i>load a floor PSD for the SEAT value</i>", css_classes=["sd-seat"],
                                  sizing_mode="stretch_width", height=190)
        self.src_map = ColumnDataSource(dict(i=[], j=[], seat=[], k3f=[], k4f=[]), name="sd-src-map")
        n = len(M.SEAT_MAP_FACTORS)
        fmap = figure(height=260, width=300, tools="hover,save", title="SEAT map (k3, k4 factors)",
                      x_range=(-0.5, n - 0.5), y_range=(-0.5, n - 0.5), x_axis_label="k3 factor",
                      y_axis_label="k4 factor", tooltips=[("k3 x", "@k3f"), ("k4 x", "@k4f"), ("SEAT", "@seat")])
        self.map_mapper = LinearColorMapper(palette=Viridis256, low=0, high=1, nan_color="lightgrey")
        fmap.rect("i", "j", 1, 1, source=self.src_map, fill_color={"field": "seat", "transform": self.map_mapper},
                  line_color=None)
        fmap.scatter([n // 2], [n // 2], marker="cross", size=14, color="white", line_width=2)
        ticks = {i: f"{f:g}" for i, f in enumerate(M.SEAT_MAP_FACTORS)}
        for ax in (fmap.xaxis, fmap.yaxis):
            ax.ticker = list(range(n))
            ax.major_label_overrides = ticks
        self.fig_map = fmap
        self.timing = FastText("timing", css_classes=["sd-timing"], width=400, height=22)

    @staticmethod
    def _shape_fig(title, name):
        # fixed ranges (set with each shape): auto ranges would follow the animation and send two range
        # changes per frame and figure back to the server
        f = figure(height=320, width=330, tools="pan,wheel_zoom,reset,save", title=title,
                   x_range=Range1d(-0.4, 1.2), y_range=Range1d(-0.5, 1.1), x_axis_label="x [m]", y_axis_label="z [m]")
        src = ColumnDataSource({k: [] for k in _SHAPE_COLS}, name=name)
        f.line("x0", "z0", source=src, color="#bbbbbb", line_width=2)
        f.line("x", "z", source=src, color="#1f77b4", line_width=3)
        return f, src

    def layout(self, message_pane):
        """The main area of the page.

        Parameters
        ----------
        message_pane : panel pane
            The page's message line (errors and information), shown on top.

        Returns
        -------
        panel.Column
        """
        return pn.Column(
            message_pane,
            pn.pane.Bokeh(self.fig_mag, sizing_mode="stretch_width"),
            pn.pane.Bokeh(self.fig_phase, sizing_mode="stretch_width"),
            self.equilibrium.pane,
            self.peaks.pane,
            pn.Row(pn.Column(self.table.pane),
                   pn.Column(self.mode_select, self.mode_text.pane, pn.pane.Bokeh(self.fig_mode), self.animate),
                   pn.Column(self.ods_text.pane, pn.pane.Bokeh(self.fig_ods))),
            pn.Row(pn.pane.Bokeh(self.fig_map), pn.Column(self.seat_text.pane, self.timing.pane)),
            sizing_mode="stretch_width",
        )

    def _on_tap(self, event):
        if event.x is None or not event.x > 0:
            return
        self._on_tap_cb(float(event.x))

    # ------------------------------------------------------------------ updating in place
    def render(self, view: dict) -> None:
        """Show ``view`` (:func:`seatdyn.explorer.viewdata.prepare`): only the columns and texts that changed are sent.

        Parameters
        ----------
        view : dict
        """
        _set_columns(self.src_cur, view["cur"], keep=("xs", "color", "label"))
        _set_columns(self.src_base, view["base"], keep=("xs", "color", "label", "ys", "ph"))
        self.fit_frf()
        self.peaks.object = view["peaks"]
        self.equilibrium.object = view["equilibrium"]
        self.table.object = view["table"]
        self.show_mode(view["mode_shape"])
        self.show_ods(view["ods"])

    def fit_frf(self) -> None:
        """Ranges of the FRF plots holding every curve shown (current, baseline, measured).

        Ranges move in nice steps and only when the curves leave them or shrink to less than half:
        a new range changes the tick labels, and a tick label of another width makes Bokeh lay out
        the whole page again (tens of ms in the browser).
        """
        mags = [np.asarray(y) for y in list(self.src_cur.data["ys"]) + list(self.src_base.data["ys"])]
        phs = [np.asarray(y) for y in list(self.src_cur.data["ph"]) + list(self.src_base.data["ph"])]
        if self.meas_glyphs[0].visible:
            mags.append(np.asarray(self.src_meas.data["mag"]))
            phs.append(np.asarray(self.src_meas.data["ph"]))
        top = max((float(np.nanmax(m)) for m in mags if m.size and np.isfinite(m).any()), default=1.0)
        lo = min((float(np.nanmin(p)) for p in phs if p.size and np.isfinite(p).any()), default=-180.0)
        hi = max((float(np.nanmax(p)) for p in phs if p.size and np.isfinite(p).any()), default=180.0)
        r = self.fig_mag.y_range
        if not (top <= r.end and top >= 0.5 * r.end and r.start == 0.0):
            r.update(start=0.0, end=_nice_ceil(1.05 * top))
        r = self.fig_phase.y_range
        if not (lo >= r.start and hi <= r.end and hi - lo >= 0.5 * (r.end - r.start)):
            r.update(start=45.0 * np.floor((lo - 5.0) / 45.0), end=45.0 * np.ceil((hi + 5.0) / 45.0))

    @staticmethod
    def _fit(fig, d):
        """Equal-aspect ranges holding the figure at every phase (frame ~ square).

        Kept while the figure stays inside them and fills at least 70 % (see :meth:`fit_frf`).
        """
        ok = np.isfinite(d["x0"])
        ax = np.hypot(d["dx"][ok], d["dx90"][ok])
        az = np.hypot(d["dz"][ok], d["dz90"][ok])
        lo_x, hi_x = float(np.min(d["x0"][ok] - ax)), float(np.max(d["x0"][ok] + ax))
        lo_z, hi_z = float(np.min(d["z0"][ok] - az)), float(np.max(d["z0"][ok] + az))
        size = max(hi_x - lo_x, hi_z - lo_z)
        xr, zr = fig.x_range, fig.y_range
        inside = xr.start <= lo_x and hi_x <= xr.end and zr.start <= lo_z and hi_z <= zr.end
        if inside and size >= 0.7 * (xr.end - xr.start):
            return
        half = 0.6 * size
        cx, cz = 0.5 * (lo_x + hi_x), 0.5 * (lo_z + hi_z)
        fig.x_range.update(start=cx - half, end=cx + half)
        fig.y_range.update(start=cz - half, end=cz + half)

    def show_mode(self, data) -> None:
        """Show a mode shape (:meth:`mode_data`).

        Parameters
        ----------
        data : (dict, str)
        """
        # the text in a fixed-size Div, not the figure's title: a new title re-lays out the figure
        _set_columns(self.src_mode, data[0], keep=("x0", "z0"))
        self.mode_text.object = f"<span class='sd-mode-text'>{data[1]}</span>"
        self._fit(self.fig_mode, data[0])

    def show_ods(self, data) -> None:
        """Show an ODS (:meth:`ods_data`) and its frequency on the FRF plots.

        Parameters
        ----------
        data : (dict, float, str)
        """
        d, f, text = data
        _set_columns(self.src_ods, d, keep=("x0", "z0"))
        self._fit(self.fig_ods, d)
        self.ods_text.object = text
        for s in self.ods_span:
            s.location, s.visible = f, True

    def show_seat(self, sv: dict, mp: dict, note: str = "") -> None:
        """Show a SEAT value and the small SEAT map around it.

        Parameters
        ----------
        sv : dict
            :func:`seatdyn.explorer.model.seat`.
        mp : dict
            :func:`seatdyn.explorer.model.seat_map_small`.
        note : str
            A remark shown under the value (e.g. the posture it is taken about).
        """
        mn = mp["minimum"]
        self.seat_text.object = (
            f"<b>SEAT</b> ({sv['response']}, {sv['weighting']}, {sv['band_hz'][0]:.3g}-{sv['band_hz'][1]:.3g} Hz): "
            f"<span class='sd-seat-value'>{sv['seat_value']:.4f}</span><br>a_w floor {sv['a_w_floor']:.4g} m/s^2, "
            f"seat {sv['a_w_seat']:.4g} m/s^2<br><small>map minimum {mn['seat_value']:.4f} at k3 x "
            f"{mn['k3_factor']:g}, k4 x {mn['k4_factor']:g}{' (on the edge)' if mn['on_edge'] else ''}</small>"
            + (f"<br><small>{html(note)}</small>" if note else ""))
        s = mp["seat"]
        n3, n4 = s.shape
        ii, jj = np.meshgrid(np.arange(n3), np.arange(n4), indexing="ij")
        lo, hi = float(np.nanmin(s)), float(np.nanmax(s))  # NaN: no static equilibrium (the mapper's grey)
        self.map_mapper.low, self.map_mapper.high = lo, max(hi, lo + 1e-12)
        _set_columns(self.src_map, dict(i=ii.ravel(), j=jj.ravel(), seat=s.ravel(),
                                        k3f=np.repeat(mp["k3_factors"], n4), k4f=np.tile(mp["k4_factors"], n3)),
                     keep=("i", "j", "k3f", "k4f"))

    def show_measured(self, m: dict) -> None:
        """Overlay a measured FRF (:func:`seatdyn.explorer.files.read_measured_frf`).

        Parameters
        ----------
        m : dict
        """
        self.src_meas.data = dict(f=m["freq"], mag=m["magnitude"],
                                  ph=m["phase_deg"] if m["phase_deg"] is not None else np.full(m["freq"].size, np.nan))
        for g in self.meas_glyphs:
            g.visible = True
        for it in self.meas_legend:
            it.visible = True
        self.fit_frf()
