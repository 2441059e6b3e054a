"""The explorer's gravity/settled options and occupant scaling in a real browser (headless Chromium).

Against the command line, for the same settings: the page's static equilibrium (hip sink, Newton
iterations) is ``seatdyn settle --json``'s; its mode table is ``seatdyn modes --settled``'s (both
readings, an exponential foam law on k3); a foam table the occupant bottoms out of and a gravity
out of range give the CLI's one-line messages in the page and the page keeps the last good
settings; the scaled occupant's modes are those of the preset ``seatdyn occupant`` writes; the saved
TOML (with its ``[gravity]``/``[foam.k3]`` tables and the scaled values) reproduces the page's
modes with a plain ``seatdyn modes FILE``.  With a floor PSD loaded, the SEAT value is
``seatdyn comfort``'s about the nominal posture and, once the settled option is on, the tangent
model's about the static equilibrium (computed here independently), with no "nominal posture"
note.  No JavaScript error; the server stops cleanly.
"""
from __future__ import annotations

import json
import os
import re
import signal
import tomllib

import pytest

from .test_explorer_browser import _DEEP, PAGE_TIMEOUT_MS, PRESET, TABLE_DECIMALS, _chromium, _cli, _table
from .test_explorer_settled import _floor, _independent_seat, _seat_grid

playwright_api = pytest.importorskip("playwright.sync_api")

pytestmark = pytest.mark.slow

#: the reference occupant of the preset (which gives none): Table A.1's 50th-percentile male, the
#: stature of the mid-male preset (Hybrid III 50th male, 1.7526 m) and its body mass (Table A.1: 78.149 kg)
REF_STATURE, REF_MASS = "1.7526", "78.149"
#: an exponential foam on k3: F = a (e^{b d} - 1), a [N], b [1/m] (small-deflection stiffness a b = 5400 N/m)
LAW_A, LAW_B = 120.0, 45.0


def _eq_text(page):
    return page.evaluate("window.__sdText('.sd-equilibrium-text')")


def _wait_eq_change(page, before, timeout=60_000):
    page.wait_for_function("(b) => { const t = window.__sdText('.sd-equilibrium-text'); "
                           "return t !== null && t !== b; }", arg=before, timeout=timeout)
    return _eq_text(page)


def _wait_table_change(page, before, timeout=60_000):
    page.wait_for_function("(b) => { const t = window.__sdText('.sd-table'); return t !== null && t !== b; }",
                           arg=before, timeout=timeout)


def _table_text(page):
    return page.evaluate("window.__sdText('.sd-table')")


def _sink(text):
    m = re.search(r"hip sink (-?[0-9.]+) mm, (\d+) Newton iterations", text)
    assert m, text
    return m.group(1), int(m.group(2))


def _cli_json(*args):
    out = _cli(*args, "--json")
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def _cli_line(*args):
    out = _cli(*args)
    assert out.returncode == 2, (out.stdout, out.stderr)
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    return lines[0]


def _seat_text(page):
    return page.evaluate("window.__sdText('.sd-slot-seat')") or ""


def _freqs(page):
    return [r[1] for r in _table(page)]


def _cli_freqs(d):
    return [f"{f:.{TABLE_DECIMALS}f}" for f in d["frequencies_hz"]]


def _fill(page, cls, value):
    box = page.locator(f".{cls} input")
    box.scroll_into_view_if_needed()
    box.fill(value)
    box.press("Enter")


def _wait_error(page, want):
    page.wait_for_function("(w) => window.__sdText('.sd-error') === w", arg=want, timeout=60_000)


def _scaled_values(stature, mass):
    """Field -> value of the preset's occupant scaled by :func:`seatdyn.model.occupant.scale_occupant`.

    (``seatdyn occupant --reference`` of this headless preset refuses to write the head's fields,
    which a headless model does not allow; the page leaves them out, as here.)
    """
    from seatdyn.model.occupant import occupant_factors, occupant_size, scale_occupant
    from seatdyn.model.params import load_preset

    ref = load_preset(PRESET)
    size = occupant_size(PRESET, float(REF_STATURE), float(REF_MASS))
    p = scale_occupant(ref, size, stature, mass)
    head_only = ("m1", "I1", "l1", "Tmax1")
    return {n: getattr(p, n) for n in occupant_factors(ref, size, stature, mass) if ref.head or n not in head_only}


def test_gravity_and_occupant_options_match_the_cli(server, tmp_path):
    browser_path = _chromium()
    if browser_path is None:
        pytest.skip("no chromium binary on PATH (Debian: apt-get install -y chromium)")
    proc, url = server
    shots = os.environ.get("SEATDYN_EXPLORE_ARTIFACTS") or str(tmp_path)
    law = tmp_path / "k3-law.toml"
    law.write_text(f'law = "exponential"\na = {LAW_A!r}\nb = {LAW_B!r}\n')
    # a static test that ends at 3 mm and 150 N: the occupant (about 440 N on k3) bottoms out
    small = tmp_path / "k3-short.csv"
    small.write_text("deflection [mm],force [N]\n0,0\n1,40\n2,90\n3,150\n")
    console = []
    with playwright_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=browser_path, headless=True,
                                     args=["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"])
        try:
            page = browser.new_page(viewport={"width": 1500, "height": 1150})
            page.on("console", lambda m: console.append((m.type, m.text)))
            page.on("pageerror", lambda e: console.append(("pageerror", str(e))))
            page.add_init_script(_DEEP)
            page.goto(url, timeout=PAGE_TIMEOUT_MS)
            page.wait_for_selector(".sd-mode-row", timeout=PAGE_TIMEOUT_MS)
            nominal = _eq_text(page)
            assert "nominal posture" in nominal
            assert _freqs(page) == _cli_freqs(_cli_json("modes", PRESET))
            # a floor PSD: SEAT about the nominal posture, as `seatdyn comfort` computes it
            floor, psd = _floor(tmp_path), str(tmp_path / "floor.csv")
            page.locator(".sd-psd-path input").fill(psd)
            page.locator(".sd-psd-path input").press("Tab")
            page.locator(".sd-psd-load button").click()
            page.wait_for_selector(".sd-seat-value", timeout=30_000)
            seat_nominal = page.locator(".sd-seat-value").inner_text()
            assert seat_nominal == f"{_cli_json('comfort', PRESET, '--floor-psd', psd)['seat_value']:.4f}"

            # 1) settled reading under standard gravity: `seatdyn settle` and `seatdyn modes --settled`
            page.locator(".sd-group-gravity .card-header").first.click()
            page.locator(".sd-settled input").check()
            text = _wait_eq_change(page, nominal)
            st = _cli_json("settle", PRESET)
            assert _sink(text) == (f"{1e3 * st['hip_sink_m']:.3f}", st["iterations"])
            assert st["hip_sink_m"] < 0  # the occupant sinks into the seat
            assert _freqs(page) == _cli_freqs(_cli_json("modes", PRESET, "--settled"))
            # SEAT and its map now about the equilibrium too: the tangent model's SEAT, computed here alone
            page.wait_for_function("() => (window.__sdText('.sd-slot-seat') || '').includes('static equilibrium')",
                                   timeout=60_000)
            from seatdyn.explorer import model as M
            from seatdyn.explorer import settled as S

            want, _ = _independent_seat(M.load_base(PRESET), S.GravityState(on=True), _seat_grid(
                M.SETTLED_POINTS_PER_DECADE), floor)
            seat_settled = page.locator(".sd-seat-value").inner_text()
            assert seat_settled == f"{want:.4f}" and seat_settled != seat_nominal
            assert "nominal posture" not in _seat_text(page)
            page.screenshot(path=os.path.join(shots, "explore-settled.png"), full_page=True)

            # 2) the preloaded reading: the nominal posture is the equilibrium (no sink)
            table = _table_text(page)
            page.locator(".sd-reading select").select_option("preloaded")
            _wait_table_change(page, table)
            assert _freqs(page) == _cli_freqs(_cli_json("modes", PRESET, "--settled", "--reading", "preloaded"))
            assert "preloaded reading" in _eq_text(page)
            text = _eq_text(page)
            page.locator(".sd-reading select").select_option("settled")
            text = _wait_eq_change(page, text)

            # 3) an exponential foam law on k3
            page.locator(".sd-foam-kind select").select_option("exponential")
            _fill(page, "sd-foam-a", f"{LAW_A:g}")
            _fill(page, "sd-foam-b", f"{LAW_B:g}")
            page.locator(".sd-foam-set button").click()
            text = _wait_eq_change(page, text)
            st = _cli_json("settle", PRESET, "--foam", f"k3={law}")
            assert _sink(text) == (f"{1e3 * st['hip_sink_m']:.3f}", st["iterations"])
            assert _freqs(page) == _cli_freqs(_cli_json("modes", PRESET, "--settled", "--foam", f"k3={law}"))
            good_table, good_eq = _table_text(page), text

            # 4) errors: the CLI's one-line messages; the page keeps the last good settings
            page.locator(".sd-foam-kind select").select_option("file")
            _fill(page, "sd-foam-path", str(small))
            page.locator(".sd-foam-set button").click()
            _wait_error(page, _cli_line("modes", PRESET, "--settled", "--foam", f"k3={small}"))
            assert "bottoms out" in page.evaluate("window.__sdText('.sd-error')")
            page.wait_for_function("() => (window.__sdText('.sd-foam-laws-text') || '').includes('k3: exponential')",
                                   timeout=30_000)
            assert _table_text(page) == good_table and _eq_text(page) == good_eq
            _fill(page, "sd-gravity-g", "-1")
            _wait_error(page, _cli_line("modes", PRESET, "--settled", "--gravity", "-1"))
            playwright_api.expect(page.locator(".sd-gravity-g input")).to_have_value("9.80665", timeout=30_000)
            assert _table_text(page) == good_table

            # 5) occupant scaling, as `seatdyn occupant --reference PRESET` scales it
            page.locator(".sd-group-occupant-size .card-header").first.click()
            _fill(page, "sd-stature", "3")
            _fill(page, "sd-mass", "60")
            _fill(page, "sd-ref-stature", REF_STATURE)
            _fill(page, "sd-ref-mass", REF_MASS)
            page.locator(".sd-scale-apply button").click()
            occ = tmp_path / "occ.toml"  # never written: the stature is refused
            _wait_error(page, _cli_line("occupant", "--reference", PRESET, "--reference-stature", REF_STATURE,
                                        "--reference-mass", REF_MASS, "--stature", "3", "--mass", "60",
                                        "--out", occ))
            _fill(page, "sd-stature", "1.6")
            page.locator(".sd-scale-apply button").click()
            _wait_table_change(page, good_table)
            page.wait_for_function("() => (window.__sdText('.sd-scaled-text') || '').includes('1.6 m')",
                                   timeout=30_000)
            # the library's scaling, called here independently, fed to `seatdyn modes` as --set values
            want = _scaled_values(1.6, 60.0)
            sets = [a for n, v in want.items() for a in ("--set", f"{n}={v!r}")]
            scaled = _cli_json("modes", PRESET, *sets, "--settled", "--foam", f"k3={law}")
            assert _freqs(page) == _cli_freqs(scaled)
            assert page.locator(".sd-box-m2 input").input_value() == f"{want['m2']:.6g}"
            assert page.locator(".sd-box-l23 input").input_value() == f"{want['l23']:.6g}"

            # 6) save: a plain `seatdyn modes FILE` (no options) reproduces the page's table
            saved = tmp_path / "settled.toml"
            page.locator(".sd-save-path input").fill(str(saved))
            page.locator(".sd-save-path input").press("Tab")
            page.locator(".sd-save button").click()
            page.wait_for_function("(p) => (window.__sdText('.sd-info') || '').includes(p)", arg=str(saved),
                                   timeout=30_000)
            doc = tomllib.loads(saved.read_text())
            assert doc["gravity"] == {"settled": True, "g": 9.80665, "reading": "settled", "neck_stiffness": 0.0}
            assert doc["foam"] == {"k3": {"law": "exponential", "a": LAW_A, "b": LAW_B}}
            assert doc["meta"]["occupant_stature"] == 1.6 and doc["meta"]["occupant_mass"] == 60.0
            assert {n: doc["values"][n] for n in want} == want
            cli = _cli_json("modes", saved)
            rows = _table(page)
            assert [r[1] for r in rows] == _cli_freqs(cli)
            assert sorted(float(r[4]) for r in rows if r[4] != "\u2013") == sorted(
                round(z, TABLE_DECIMALS) for z in cli["damping_ratios"])
            assert cli["frequencies_hz"] == scaled["frequencies_hz"]  # bit for bit, as the options give them
            # the SEAT shown is about the equilibrium the views are about (it follows them, never a state
            # that is not on the page): its note's hip sink is the page's
            sink = _sink(_eq_text(page))[0]
            page.wait_for_function("(s) => (window.__sdText('.sd-slot-seat') || '').includes('hip sink ' + s + ' mm')",
                                   arg=sink, timeout=60_000)
            assert "settled reading" in _seat_text(page)
            page.screenshot(path=os.path.join(shots, "explore-settled-after.png"), full_page=True)
        finally:
            browser.close()

    assert [c for c in console if c[0] in ("error", "pageerror")] == []
    proc.send_signal(signal.SIGINT)
    rc = proc.wait(30)
    err = proc.stderr.read()
    assert rc == 0, err
    assert "Traceback" not in err and "ERROR" not in err, err
