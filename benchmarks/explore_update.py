"""How fast ``raildamp explore`` answers: the start (command to URL, command to kernels
ready) and the update after a slider moves (a key press on the csky slider to the new
transmissibility curve drawn in the page), in the real Chromium through Playwright.

    python benchmarks/explore_update.py [--moves 12] [--chromium /usr/bin/chromium]

Prints the start times and the median, min and max of the updates (the page's default: the
quarter model, 4 laws and passive × 40 frequencies × 100 s at 1 ms). Needs the
``explore`` extra, Playwright and Debian's ``chromium``. The machine is shared: quote the
median and run it twice.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import threading
import time

CSKY = '[id=\'{"key":"csky","type":"param"}\'] [role=slider]'
_TICKET = ("() => { const a = document.getElementById('answer-id'); "
           "return a ? a.dataset.ticket : null; }")
_DRAWN = """(old) => {
    const a = document.getElementById("answer-id");
    const g = document.querySelector("#graph-transmissibility .js-plotly-plot");
    return a && a.dataset.ticket !== old && g && g.data && g.data.length > 0;
}"""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--moves", type=int, default=12)
    parser.add_argument("--chromium", default="/usr/bin/chromium")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "raildamp", "explore", "--no-browser",
                             "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    url, ready = None, threading.Event()
    marks: dict[str, float] = {}

    def read() -> None:
        nonlocal url
        for line in proc.stdout:
            if "serving on " in line and url is None:
                url = line.split("serving on ", 1)[1].split()[0]
                marks["url"] = time.perf_counter() - t0
                ready.set()
            if "ready" in line.lower() and "kernels" not in marks:
                marks["kernels"] = time.perf_counter() - t0
        ready.set()

    threading.Thread(target=read, daemon=True).start()
    ready.wait(600)
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=args.chromium, headless=True,
                                        args=["--no-sandbox", "--disable-gpu"])
            page = browser.new_page(viewport={"width": 1500, "height": 1000})
            page.goto(url, timeout=600_000)
            page.wait_for_function(_DRAWN, arg="none", timeout=600_000)
            page.wait_for_function("() => document.querySelector('#status-text') && "
                                   "document.querySelector('#status-text').dataset.ready "
                                   "=== '1'", timeout=600_000)
            marks.setdefault("kernels", time.perf_counter() - t0)
            thumb = page.locator(CSKY)
            thumb.focus()
            times = []
            for _ in range(args.moves):
                old = page.evaluate(_TICKET)
                start = time.perf_counter()
                thumb.press("ArrowLeft")
                page.wait_for_function(_DRAWN, arg=old, timeout=120_000)
                times.append(time.perf_counter() - start)
                time.sleep(0.3)
            browser.close()
    finally:
        proc.terminate()
        proc.wait(30)
    print(f"start: URL after {marks['url']:.2f} s, kernels ready after {marks['kernels']:.1f} s")
    print(f"update after a slider move ({len(times)} moves): median "
          f"{statistics.median(times):.2f} s, {min(times):.2f}-{max(times):.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
