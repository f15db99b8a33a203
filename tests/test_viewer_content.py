"""The HTML viewer draws the data it was given (headless Debian Chromium via Playwright).

The cross-track plot's line is found by its colour (the first run's, ``#1f77b4``) column by
column and compared with the run's ``e(t)`` mapped through the plot's own axes (the margins
and the 5 % padding of ``viewer.html``): a different series draws different pixels, a zeroed
series a flat line at ``e = 0``, and the other plots do not change when only ``e`` does.
"""

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pytest

from snakepath import Scenario, simulate
from snakepath.metrics import CONVERGENCE_BAND_M
from snakepath.viz import viewer

CHROMIUM = next(
    (p for p in ("/usr/bin/chromium", shutil.which("chromium") or "", shutil.which("chromium-browser") or "")
     if p and Path(p).is_file()),
    None,
)  # fmt: skip

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium binary (apt-get install chromium)")

#: the plot margins of viewer.html's makePlot (CSS pixels; the page runs at devicePixelRatio 1)
MARGIN_L, MARGIN_R, MARGIN_T, MARGIN_B = 54, 10, 18, 30

#: per column inside the axes (rows MARGIN_T .. height - MARGIN_B, so no tick label, axis title
#: or plot title counts), the weighted mean row of the pixels that hold the line's colour
#: ``#1f77b4`` anti-aliased over whatever lies under it. Everything else drawn under or next to
#: the line has red == blue: white, the grid (#eee), the axes (#999), the e = 0 line (#bbb), the
#: tick labels (#444) and the shaded band (rgba(44, 160, 44, 0.15)); the time cursor (#d00) has
#: red > blue. A blend p = w C + (1 - w) B over such a B has blue - red = w (0xb4 - 0x1f), which
#: gives the line's coverage w whatever the background, band or not.
LINE_PROFILE_JS = """([sel, top, bottom]) => {
  const c = document.querySelector(sel);
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  const rows = [];
  for (let x = 0; x < c.width; x++) {
    let sum = 0, n = 0;
    for (let y = top; y < c.height - bottom; y++) {
      const k = 4 * (y * c.width + x);
      const w = (d[k + 2] - d[k]) / (0xb4 - 0x1f);
      if (w > 0.1) { sum += w * y; n += w; }
    }
    rows.push(n ? sum / n : null);
  }
  return { rows, width: c.width, height: c.height };
}"""

PIXELS_JS = """(sel) => { const c = document.querySelector(sel);
  return Array.from(c.getContext('2d').getImageData(0, 0, c.width, c.height).data); }"""


@pytest.fixture(scope="module")
def runs():
    data = Scenario.paper().to_dict()
    data["simulation"]["t_final"] = 30.0
    base = simulate(Scenario.from_dict(data))
    wavy = dataclasses.replace(base, cross_track=base.cross_track * (0.6 + 0.4 * np.cos(base.t / 3.0)))
    zero = dataclasses.replace(base, cross_track=np.zeros_like(base.cross_track))
    return {"base": base, "wavy": wavy, "zero": zero}


@pytest.fixture(scope="module")
def drawn(runs, tmp_path_factory):
    """For each run: the cross-track line's row per column, and every pixel of each plot."""
    from playwright.sync_api import sync_playwright

    folder = tmp_path_factory.mktemp("viewer-content")
    out = {}
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        try:
            for name, result in runs.items():
                page = browser.new_page(viewport={"width": 1200, "height": 800})
                page.goto(viewer.write_html(result, folder / f"{name}.html").as_uri())
                page.wait_for_selector("body[data-ready='1']", timeout=60_000)
                profile = page.evaluate(LINE_PROFILE_JS, ["#plot-e", MARGIN_T, MARGIN_B])
                pixels = {
                    p: np.array(page.evaluate(PIXELS_JS, p)) for p in ("#plot-e", "#plot-phi", "#plot-tau")
                }
                out[name] = (profile, pixels)
                page.close()
        finally:
            browser.close()
    return out


def _expected_rows(result, width, height):
    """Where viewer.html puts e(t): x from the time axis, y from the data range widened to show
    the whole +-5 cm band, then padded by 5 %."""
    t, e = result.t, result.cross_track
    lo, hi = float(np.nanmin(e)), float(np.nanmax(e))
    lo, hi = min(lo, -CONVERGENCE_BAND_M), max(hi, CONVERGENCE_BAND_M)  # the band always shows
    pad = 0.05 * (hi - lo)
    lo, hi = lo - pad, hi + pad
    cols = np.arange(width)
    tc = t[0] + (cols - MARGIN_L) / (width - MARGIN_L - MARGIN_R) * (t[-1] - t[0])
    inside = (tc >= t[0]) & (tc <= t[-1])
    rows = MARGIN_T + (height - MARGIN_T - MARGIN_B) * (hi - np.interp(tc, t, e)) / (hi - lo)
    return cols[inside], rows[inside]


def _measured(profile, cols):
    rows = np.array([np.nan if r is None else r for r in profile["rows"]], dtype=float)
    return rows[cols]


@pytest.mark.parametrize("name", ["base", "wavy"])
def test_the_cross_track_line_is_the_data(runs, drawn, name):
    profile, _ = drawn[name]
    cols, expected = _expected_rows(runs[name], profile["width"], profile["height"])
    got = _measured(profile, cols)
    seen = np.isfinite(got)
    assert seen.mean() > 0.9, "the line is missing from most columns"
    err = np.abs(got[seen] - expected[seen])
    assert np.median(err) < 1.5 and np.quantile(err, 0.95) < 4.0, (np.median(err), err.max())
    # not a flat line: the line rises and falls as far as e does (base: 1 -> 0.89 in 30 s, some
    # 10 px now that the axis also holds the band; wavy: far more)
    swing = np.ptp(expected[seen])
    assert swing > 5.0 and abs(np.ptp(got[seen]) - swing) < 2.0, (np.ptp(got[seen]), swing)


def test_different_data_draw_different_pixels(drawn):
    (p_base, px_base), (p_wavy, px_wavy) = drawn["base"], drawn["wavy"]
    rows_base = np.array([np.nan if r is None else r for r in p_base["rows"]], dtype=float)
    rows_wavy = np.array([np.nan if r is None else r for r in p_wavy["rows"]], dtype=float)
    both = np.isfinite(rows_base) & np.isfinite(rows_wavy)
    assert np.nanmax(np.abs(rows_base[both] - rows_wavy[both])) > 20
    assert (px_base["#plot-e"] != px_wavy["#plot-e"]).mean() > 0.001
    # the same phi_0 and torques: those plots are pixel for pixel the same
    np.testing.assert_array_equal(px_base["#plot-phi"], px_wavy["#plot-phi"])
    np.testing.assert_array_equal(px_base["#plot-tau"], px_wavy["#plot-tau"])


def test_a_zeroed_series_draws_a_flat_line_at_zero(runs, drawn):
    profile, _ = drawn["zero"]
    cols, expected = _expected_rows(runs["zero"], profile["width"], profile["height"])
    got = _measured(profile, cols)
    seen = np.isfinite(got)
    assert seen.mean() > 0.9
    flat = np.median(got[seen])
    # flat (a few columns also catch the anti-aliased edges of the axis labels' glyphs)
    assert np.quantile(np.abs(got[seen] - flat), 0.95) <= 0.5
    assert abs(flat - np.median(expected)) <= 1.0 and np.ptp(expected) == 0  # at e = 0, mid-plot
