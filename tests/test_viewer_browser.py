"""The HTML viewer in headless Chromium (Debian's ``chromium`` package, driven by Playwright
from PyPI; no browser download): no console errors, the canvas is drawn, play moves the frame.

Skipped only when no Chromium binary is installed (``.ci/run`` installs it when it can).
"""

import shutil
import time
from pathlib import Path

import pytest

from snakepath import Scenario, simulate
from snakepath.viz import viewer

CHROMIUM = next(
    (p for p in ("/usr/bin/chromium", shutil.which("chromium") or "", shutil.which("chromium-browser") or "")
     if p and Path(p).is_file()),
    None,
)  # fmt: skip

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium binary (apt-get install chromium)")


@pytest.fixture(scope="module")
def page_file(tmp_path_factory):
    data = Scenario.paper().to_dict()
    data["simulation"]["t_final"] = 30.0
    result = simulate(Scenario.from_dict(data))
    return viewer.write_html(result, tmp_path_factory.mktemp("viewer") / "run.html")


def _canvas_ink(page, selector):
    """Fraction of the canvas's pixels that are not white."""
    return page.evaluate(
        """(sel) => { const c = document.querySelector(sel);
             const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
             let ink = 0;
             for (let k = 0; k < d.length; k += 4) if (d[k] < 250 || d[k+1] < 250 || d[k+2] < 250) ink++;
             return ink / (d.length / 4); }""",
        selector,
    )


def test_viewer_plays_in_chromium(page_file):
    from playwright.sync_api import sync_playwright

    errors = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        try:
            page = browser.new_page(viewport={"width": 1200, "height": 800})
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.on(
                "request",
                lambda r: errors.append(f"network: {r.url}") if not r.url.startswith("file:") else None,
            )
            start = time.perf_counter()
            page.goto(page_file.as_uri())
            page.wait_for_selector("body[data-ready='1']", timeout=10_000)
            load_s = time.perf_counter() - start
            print(f"viewer ready in {load_s:.2f} s")  # shown with -s; the budget is 2 s (not asserted)
            assert _canvas_ink(page, "#scene") > 0.002, "scene canvas is blank"
            for plot in ("#plot-e", "#plot-phi", "#plot-tau"):
                assert _canvas_ink(page, plot) > 0.002, f"{plot} is blank"
            before = int(page.evaluate("document.body.dataset.frame"))
            scene_before = page.locator("#scene").screenshot()
            page.click("#play")
            page.wait_for_function(f"Number(document.body.dataset.frame) > {before + 5}", timeout=5_000)
            page.click("#play")  # pause
            assert page.inner_text("#play") == "Play"
            assert page.locator("#scene").screenshot() != scene_before
            page.fill("#scrub", "1000")
            page.dispatch_event("#scrub", "input")
            assert float(page.evaluate("document.body.dataset.time")) == pytest.approx(30.0)
            page.click("#follow")
            assert _canvas_ink(page, "#scene") > 0.002
        finally:
            browser.close()
    assert errors == []
