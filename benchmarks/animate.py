"""Wall time and file size of the animation and the HTML viewer on the paper's 300 s run.

    python benchmarks/animate.py [--gif] [--out DIR]

Prints a markdown table (docs/results.md quotes it). The viewer's load time is measured in
headless Chromium when Debian's ``chromium`` and Playwright are installed.
"""

import argparse
import shutil
import tempfile
import time
from pathlib import Path

from snakepath import Scenario, simulate
from snakepath.viz import animation, viewer


def _chromium_ready_seconds(page_file: Path) -> float | None:
    binary = shutil.which("chromium")
    if binary is None:
        return None
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=binary, args=["--no-sandbox"])
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 720})
            start = time.perf_counter()
            page.goto(page_file.as_uri())
            page.wait_for_selector("body[data-ready='1']")
            return time.perf_counter() - start
        finally:
            browser.close()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gif", action="store_true", help="also time the GIF (slower)")
    parser.add_argument("--out", default=None, help="keep the files in this folder")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp())
    out.mkdir(parents=True, exist_ok=True)
    result = simulate(Scenario.paper())
    rows = []
    targets = ["paper.mp4"] + (["paper.gif"] if args.gif else [])
    for name in targets:
        start = time.perf_counter()
        path = animation.animate(result, out / name)
        rows.append((f"animate → {name} (10x)", time.perf_counter() - start, path.stat().st_size))
    start = time.perf_counter()
    page = viewer.write_html(result, out / "paper.html")
    rows.append(("view → paper.html", time.perf_counter() - start, page.stat().st_size))
    ready = _chromium_ready_seconds(page)
    print("| what | wall time [s] | file [MB] |")
    print("|---|---|---|")
    for what, seconds, size in rows:
        print(f"| {what} | {seconds:.1f} | {size / 1e6:.2f} |")
    shown = "—" if ready is None else f"{ready:.2f}"
    print(f"| viewer ready in headless Chromium | {shown} | — |")


if __name__ == "__main__":
    main()
