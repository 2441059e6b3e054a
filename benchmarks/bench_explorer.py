"""Explorer responsiveness: slider release -> updated views, measured in a real browser.

One command (``PYTHONPATH=src python benchmarks/bench_explorer.py``): starts ``seatdyn explore`` on a
free loopback port, opens the page in Debian's headless Chromium (Playwright, the system binary),
drags the k3 slider ``--releases`` times (default 15) and prints the median and range of the time
from the pointerup to the moment the page shows the new first hip peak AND the new mode table and
the next frame has been rendered (the plots repaint in it), both in page time (``performance.now()``).
At that moment the data of the FRF magnitude/phase, mode-shape and ODS plots must be new too (the
update is one message; the benchmark checks it in the page and stops if one is not).  Beside it, as
the named baseline of the same run, the server's own share (compute in the worker thread + building
the update) as the page reports it.

``--trace FILE`` records a Chrome DevTools performance trace of the releases (open it in
chrome://tracing or the DevTools Performance panel); ``--json`` prints the numbers as JSON;
``--settled`` measures with the gravity/settled options on (the static equilibrium per release);
``--seat`` loads a floor PSD first and also reports release -> SEAT value and map updated (they are
computed after the other views are sent, so they come later; without a floor PSD there is no SEAT).
The issue's target is 100 ms on the 2-core machine; the load average is printed with the result.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import socket
import statistics
import subprocess
import sys
import time

PRESET = "mannequin-headless-baseline"
TARGET_MS = 100.0

_INIT = """
window.__sdDeep = function (sel) {
  const out = [];
  const walk = (root) => {
    root.querySelectorAll(sel).forEach((e) => out.push(e));
    root.querySelectorAll('*').forEach((e) => { if (e.shadowRoot) walk(e.shadowRoot); });
  };
  walk(document);
  return out;
};
window.__sdText = function (sel) { const e = window.__sdDeep(sel); return e.length ? e[0].textContent : null; };
window.__sdUp = null;
document.addEventListener('pointerup', () => { window.__sdUp = performance.now(); performance.mark('sd-up'); }, true);
// release -> views updated: a MutationObserver on the peak text and the mode table, then the end of
// the next rendered frame (the plots repaint in it); pointerup and that moment both in page time
// the data sources of the other views (FRF magnitude and phase, mode shape, ODS; the SEAT map): at the
// measured moment each must hold new data (the update is one message; checked, not assumed)
window.__sdSources = function (names) {
  const doc = window.Bokeh.documents[0];
  return names.map(([n, c]) => { const m = doc.get_model_by_name(n); return [n, c, m, m ? m.data[c] : null]; });
};
window.__sdStale = function (snap) {
  return snap.filter(([n, c, m, col]) => m === null || m.data[c] === undefined || m.data[c] === col).map(([n]) => n);
};
window.__sdArm = function () {
  window.__sdDone = null;
  window.__sdPainted = null;
  window.__sdStaleViews = null;
  const snap = window.__sdSources([['sd-src-frf', 'ys'], ['sd-src-mode', 'dx'], ['sd-src-ods', 'dx']]);
  const seen = new Set();
  const obs = [];
  ['.sd-peaks', '.sd-modes'].forEach((sel, i) => {
    const host = window.__sdDeep(sel)[0];
    if (!host) return;
    const o = new MutationObserver(() => {
      seen.add(i);
      if (seen.size === 2 && window.__sdDone === null) {
        window.__sdDone = performance.now();
        obs.forEach((x) => x.disconnect());
        // the plots repaint in the next animation frame: the time after that frame was rendered
        requestAnimationFrame(() => {
          const ch = new MessageChannel();
          ch.port1.onmessage = () => {
            window.__sdPainted = performance.now();
            performance.mark('sd-painted');
            window.__sdStaleViews = window.__sdStale(snap);
          };
          ch.port2.postMessage(0);
        });
      }
    });
    const opts = {subtree: true, childList: true, characterData: true};
    o.observe(host, opts);
    if (host.shadowRoot) o.observe(host.shadowRoot, opts);
    obs.push(o);
  });
};
// release -> SEAT value and map updated (they follow the other views, --seat): the SEAT text changed
// (the map's source changes in the same message), then the end of the next rendered frame
window.__sdArmSeat = function () {
  window.__sdSeatPainted = null;
  window.__sdSeatStale = null;
  const snap = window.__sdSources([['sd-src-map', 'seat']]);
  const host = window.__sdDeep('.sd-seat')[0];
  const o = new MutationObserver(() => {
    o.disconnect();
    requestAnimationFrame(() => {
      const ch = new MessageChannel();
      ch.port1.onmessage = () => {
        window.__sdSeatPainted = performance.now();
        window.__sdSeatStale = window.__sdStale(snap);
      };
      ch.port2.postMessage(0);
    });
  });
  const opts = {subtree: true, childList: true, characterData: true};
  o.observe(host, opts);
  if (host.shadowRoot) o.observe(host.shadowRoot, opts);
};
"""

_WAIT = """
([peak, table]) => {
  const p = window.__sdText('.sd-hip-peak'), t = window.__sdText('.sd-table');
  return p !== null && t !== null && p !== peak && t !== table && window.__sdDone !== null;
}
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _drag(page, name: str, dx: float) -> None:
    handle = page.locator(f".sd-slider-{name} .noUi-handle").first
    handle.scroll_into_view_if_needed()
    box = handle.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for k in range(1, 6):
        page.mouse.move(x + dx * k / 5, y)
    page.mouse.up()


def _floor_psd(folder: str) -> str:
    """A floor PSD CSV (0.5-80 Hz) for the SEAT value, as the browser test writes it."""
    path = os.path.join(folder, "floor.csv")
    with open(path, "w") as fh:
        fh.write("f [Hz],psd [(m/s^2)^2/Hz]\n0.5,0.01\n2,0.02\n8,0.02\n20,0.01\n80,0.002\n")
    return path


def measure(releases: int = 15, trace: str | None = None, settled: bool = False, preset: str = PRESET,
            seat: bool = False) -> dict:
    """Drag the k3 slider ``releases`` times; return the release->views times [ms] and the server's share.

    Parameters
    ----------
    releases : int
        Number of slider releases measured.
    trace : str, optional
        Path of a Chrome DevTools trace (JSON) of the releases.
    settled : bool
        Tick the page's "work about the static equilibrium" box first.
    preset : str
        Preset the server starts with.
    seat : bool
        Load a floor PSD first, so that every release also updates the SEAT value and map (they
        follow the other views); their times are ``release_to_seat_ms``.

    Returns
    -------
    dict
        ``release_to_views_ms`` (list), ``server_ms`` (list of [compute, views] per release), ``load``;
        with ``seat`` also ``release_to_seat_ms`` (list).
    """
    from playwright.sync_api import sync_playwright

    browser_path = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser_path is None:
        raise SystemExit("bench_explorer: no chromium on PATH (Debian: apt-get install -y chromium)")
    port = _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "seatdyn", "explore", preset, "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ, PYTHONUNBUFFERED="1"))
    out = {"release_to_views_ms": [], "server_ms": []}
    if seat:
        import tempfile

        out["release_to_seat_ms"] = []
        psd = _floor_psd(tempfile.mkdtemp(prefix="bench-explorer-"))
    try:
        url = re.search(r"(http://\S+/)", proc.stdout.readline()).group(1)
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=browser_path, headless=True,
                                         args=["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"])
            try:
                page = browser.new_page(viewport={"width": 1500, "height": 1150})
                page.add_init_script(_INIT)
                page.goto(url, timeout=120_000)
                page.wait_for_selector(".sd-mode-row", timeout=120_000)
                if settled:
                    page.locator(".sd-group-gravity .card-header").first.click()
                    page.locator(".sd-settled input").check()
                    page.wait_for_function("() => (window.__sdText('.sd-equilibrium-text') || '').includes('sink')",
                                           timeout=60_000)
                if seat:
                    page.locator(".sd-psd-path input").fill(psd)
                    page.locator(".sd-psd-path input").press("Tab")
                    page.locator(".sd-psd-load button").click()
                    page.wait_for_selector(".sd-seat-value", timeout=60_000)
                time.sleep(1.0)
                if trace:
                    browser.start_tracing(page=page, path=trace, screenshots=False,
                                          categories=["devtools.timeline", "blink.user_timing", "toplevel", "v8"])
                # +-0.5 decades of k3 about the preset (the settled solve: +-0.25; at about 3.8 x k3 the
                # library's Newton continuation stops converging, which the page reports as the CLI does)
                step, back = (15, 15) if settled else (30, 26)
                for i in range(releases):
                    for attempt in range(3):  # a drag the slider did not take (no new value) is done again
                        k3 = page.locator(".sd-box-k3 input").input_value()
                        before = page.evaluate("window.__sdArm(), [window.__sdText('.sd-hip-peak'), "
                                               "window.__sdText('.sd-table')]")
                        if seat:
                            seat_before = page.evaluate("window.__sdArmSeat(), window.__sdText('.sd-slot-seat')")
                        _drag(page, "k3", step if i % 2 == 0 else -back)
                        page.mouse.move(5, 5)
                        try:
                            page.wait_for_function("() => window.__sdPainted !== null", polling="raf",
                                                   timeout=5_000 if attempt < 2 else 30_000)
                            break
                        except Exception:  # noqa: BLE001
                            if page.locator(".sd-box-k3 input").input_value() != k3 or attempt == 2:
                                raise SystemExit(f"bench_explorer: release {i + 1}: no update of the views; page: "
                                                 f"{page.evaluate('window.__sdText(`.sd-error`)')!r}") from None
                    page.wait_for_function(_WAIT, arg=before, polling="raf", timeout=30_000)
                    stale = page.evaluate("window.__sdStaleViews")
                    if stale:
                        raise SystemExit(f"bench_explorer: release {i + 1}: {stale} not updated at the measured moment")
                    out["release_to_views_ms"].append(page.evaluate("window.__sdPainted - window.__sdUp"))
                    if seat:
                        page.wait_for_function("(t) => window.__sdSeatPainted !== null && "
                                               "window.__sdText('.sd-slot-seat') !== t", arg=seat_before, polling="raf",
                                               timeout=30_000)
                        if page.evaluate("window.__sdSeatStale"):
                            raise SystemExit(f"bench_explorer: release {i + 1}: the SEAT map was not updated with "
                                             "its value")
                        out["release_to_seat_ms"].append(page.evaluate("window.__sdSeatPainted - window.__sdUp"))
                    txt = page.evaluate("window.__sdText('.sd-timing-text')") or ""
                    out["server_ms"].append([float(v) for v in re.findall(r"([0-9.]+) ms", txt)][:2])
                    time.sleep(0.3)
                if trace:
                    browser.stop_tracing()
            finally:
                browser.close()
    finally:
        proc.terminate()
        proc.wait(30)
    out["load"] = os.getloadavg()
    return out


def trace_cpu(path: str) -> list:
    """Per release: (wall, CPU) [ms] of the browser's main thread from pointerup to the rendered frame.

    From a trace of :func:`measure` (``--trace``): between each ``sd-up`` and the next ``sd-painted``
    user-timing mark, the thread time (``tdur``) of the renderer main thread's top-level tasks.  CPU
    time counts what the page costs, independent of how loaded the machine is.

    Parameters
    ----------
    path : str
        The trace file.

    Returns
    -------
    list of (float, float)
    """
    with open(path) as fh:
        d = json.load(fh)
    ev = d["traceEvents"] if isinstance(d, dict) else d
    names = {(e["pid"], e["tid"]): e["args"]["name"] for e in ev
             if e.get("ph") == "M" and e.get("name") == "thread_name"}
    main = {k for k, v in names.items() if v == "CrRendererMain"}
    marks = sorted((e["ts"], e["name"]) for e in ev
                   if e.get("name") in ("sd-up", "sd-painted") and e.get("ph") in "RIn")
    tasks = sorted((e for e in ev if e.get("ph") == "X" and (e["pid"], e["tid"]) in main and e["name"] in
                    ("RunTask", "ThreadControllerImpl::RunTask") and "tdur" in e), key=lambda e: (e["ts"], -e["dur"]))
    top, end = [], -1.0  # outermost tasks only (this Chromium nests a RunTask in each ThreadControllerImpl::RunTask)
    for t in tasks:
        if t["ts"] >= end:
            top.append(t)
            end = t["ts"] + t["dur"]
    tasks = top
    out, up = [], None
    for ts, name in marks:
        if name == "sd-up":
            up = ts
        elif up is not None:
            cpu = sum(t["tdur"] * max(0.0, min(t["ts"] + t["dur"], ts) - max(t["ts"], up)) / t["dur"]
                      for t in tasks if t["dur"] > 0 and t["ts"] < ts and t["ts"] + t["dur"] > up)
            out.append(((ts - up) / 1e3, cpu / 1e3))
            up = None
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--releases", type=int, default=15)
    ap.add_argument("--trace", metavar="FILE")
    ap.add_argument("--settled", action="store_true")
    ap.add_argument("--seat", action="store_true", help="load a floor PSD: SEAT value and map update too")
    ap.add_argument("--preset", default=PRESET, help=f"preset name or TOML file to explore (default {PRESET})")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    r = measure(args.releases, args.trace, args.settled, preset=args.preset, seat=args.seat)
    t = r["release_to_views_ms"]
    srv = [sum(s) for s in r["server_ms"] if s]
    r.update(median_ms=statistics.median(t), min_ms=min(t), max_ms=max(t), target_ms=TARGET_MS,
             server_median_ms=statistics.median(srv) if srv else None)
    if args.json:
        print(json.dumps(r))
        return 0
    print(f"explorer slider release -> views updated ({len(t)} releases{', settled' if args.settled else ''}): "
          f"median {r['median_ms']:.0f} ms, range {r['min_ms']:.0f}-{r['max_ms']:.0f} ms (target {TARGET_MS:.0f} ms)")
    if args.seat:
        st = r["release_to_seat_ms"]
        print(f"  release -> SEAT value and map updated (they follow the views above): median "
              f"{statistics.median(st):.0f} ms, range {min(st):.0f}-{max(st):.0f} ms")
    if srv:
        print(f"  baseline, the server's share (compute + building the update): median {r['server_median_ms']:.1f} ms,"
              f" range {min(srv):.1f}-{max(srv):.1f} ms")
    print("  load average (1, 5, 15 min): " + ", ".join(f"{v:.2f}" for v in r["load"]))
    if args.trace:
        cpu = [c for _, c in trace_cpu(args.trace)]
        if cpu:
            print(f"  browser main thread CPU from release to the rendered frame (trace): median "
                  f"{statistics.median(cpu):.1f} ms, range {min(cpu):.1f}-{max(cpu):.1f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
