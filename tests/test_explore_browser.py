"""raildamp explore end to end: ``raildamp explore --no-browser --port 0`` driven in the real
Chromium through Playwright (``executable_path``: the system browser, nothing downloaded).

Checks that the page loads without console errors, that moving a gain slider changes the
transmissibility curve's data, that a pinned curve stays, that the URL round-trips the
state, that the exported command reproduces the page's table within 1e-9, that a link to
the full vehicle draws its damping ratio against speed with the critical speed marked, and
that Ctrl-C stops the server cleanly. Needs Debian's ``chromium`` (``.ci/run`` installs it): skipped
when it is missing, except under CI (``CI=true``), where that is a failure. Every wait is on
the page's state (the answer's ticket and query), with generous timeouts for a loaded
2-core machine and a first compilation.

``RAILDAMP_SCREENSHOT=docs`` also writes the page's screenshot to docs/images/explore.png
(the README's picture).
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
from browser import chromium

pytestmark = [pytest.mark.browser, pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[1]
#: A first start compiles every law's kernels (about 40 s cold on two cores).
START_TIMEOUT_S = 300
ANSWER_TIMEOUT_MS = 120_000
CSKY = '[id=\'{"key":"csky","type":"param"}\'] [role=slider]'


@pytest.fixture(scope="module")
def server():
    """``raildamp explore --no-browser --port 0``: (process, URL read from its stdout)."""
    proc = subprocess.Popen([sys.executable, "-m", "raildamp", "explore", "--no-browser",
                             "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL, text=True, cwd=ROOT)
    found: dict[str, str] = {}
    ready = threading.Event()

    def read() -> None:
        for line in proc.stdout:
            if "serving on " in line and "url" not in found:
                found["url"] = line.split("serving on ", 1)[1].split()[0]
                ready.set()
        ready.set()

    threading.Thread(target=read, daemon=True).start()
    ready.wait(START_TIMEOUT_S)
    if "url" not in found:
        proc.kill()
        pytest.fail(f"no URL on stdout: {proc.stderr.read()[-2000:]}")
    yield proc, found["url"]
    if proc.poll() is None:
        proc.kill()
        proc.wait(30)
    proc.stdout.close()
    proc.stderr.close()


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    path = chromium()
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=path, headless=True,
                              args=["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"])
        yield b
        b.close()


def _open(browser, url: str):
    page = browser.new_page(viewport={"width": 1500, "height": 1000})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url, timeout=ANSWER_TIMEOUT_MS)
    return page, errors


def _answer(page, *, after: str | None = None, query_has: str | None = None) -> dict:
    """Wait for an answer newer than ticket ``after`` (and whose query has ``query_has``)."""
    page.wait_for_function(
        """([after, has]) => {
            const a = document.getElementById("answer-id");
            if (!a) return false;
            if (after !== null && a.dataset.ticket === after) return false;
            if (has !== null && !a.dataset.query.includes(has)) return false;
            const g = document.querySelector("#graph-transmissibility .js-plotly-plot");
            return g && g.data && g.data.length > 0;
        }""", arg=[after, query_has], timeout=ANSWER_TIMEOUT_MS)
    return page.evaluate("""() => {
        const a = document.getElementById("answer-id");
        const g = document.querySelector("#graph-transmissibility .js-plotly-plot");
        const table = {};
        document.querySelectorAll("#law-table tr[data-law]").forEach(tr => {
            const row = {};
            tr.querySelectorAll("td[data-key]").forEach(td => {
                row[td.dataset.key] = parseFloat(td.dataset.value); });
            table[tr.dataset.law] = row; });
        return {ticket: a.dataset.ticket, query: a.dataset.query, table: table,
                curves: g.data.map(t => ({meta: t.meta, name: t.name, y: Array.from(t.y)}))};
    }""")


def _curve(answer: dict, law: str, *, pinned: bool = False) -> np.ndarray:
    """The transmissibility curve of ``law`` on the page (its pinned one with ``pinned``)."""
    if pinned:
        (trace,) = [t for t in answer["curves"] if t["name"] == f"{law} (pinned)"]
    else:
        (trace,) = [t for t in answer["curves"] if t["meta"] == law]
    return np.array(trace["y"], dtype=float)


def test_explore_end_to_end(server, browser, tmp_path):
    from raildamp.explore.engine import TABLE_METRICS, law_table

    proc, url = server
    assert url.startswith("http://127.0.0.1:")
    page, errors = _open(browser, url)
    first = _answer(page)
    page.wait_for_function("() => document.querySelector('#status-text') && "
                           "document.querySelector('#status-text').dataset.ready === '1'",
                           timeout=ANSWER_TIMEOUT_MS)
    assert set(first["table"]) == {"passive", "sh", "new-sh", "sh-dv", "new-sh-dv"}
    sh_before = _curve(first, "sh")

    # moving the csky slider (10 steps of 500 N·s/m down) moves SH's transmissibility
    thumb = page.locator(CSKY)
    assert thumb.get_attribute("aria-valuenow") == "50000"
    thumb.focus()
    for _ in range(10):
        thumb.press("ArrowLeft")
    moved = _answer(page, after=first["ticket"], query_has="csky=45000.0")
    sh_after = _curve(moved, "sh")
    assert np.max(np.abs(sh_after - sh_before)) > 1e-4
    np.testing.assert_array_equal(_curve(moved, "passive"), _curve(first, "passive"))

    # a pinned curve stays while the slider moves on
    page.click("#pin")
    page.wait_for_function("() => document.querySelector('#graph-transmissibility "
                           ".js-plotly-plot').data.some(t => t.meta === 'pinned')",
                           timeout=ANSWER_TIMEOUT_MS)
    for _ in range(10):
        thumb.press("ArrowLeft")
    later = _answer(page, after=moved["ticket"], query_has="csky=40000.0")
    np.testing.assert_array_equal(_curve(later, "sh", pinned=True), sh_after)
    assert np.max(np.abs(_curve(later, "sh") - sh_after)) > 1e-4

    # the page with a pinned setting: the README's picture
    shot = tmp_path / "explore.png"
    page.screenshot(path=str(shot), full_page=False)
    assert shot.stat().st_size > 10_000
    if os.environ.get("RAILDAMP_SCREENSHOT") == "docs":
        shutil.copyfile(shot, ROOT / "docs" / "images" / "explore.png")

    # the URL round-trips the state: a second page from the link shows the same numbers
    assert "csky=40000.0" in page.url
    other, other_errors = _open(browser, page.url)
    again = _answer(other, query_has="csky=40000.0")
    assert other.locator(CSKY).get_attribute("aria-valuenow") == "40000"
    assert again["table"] == later["table"]
    np.testing.assert_array_equal(_curve(again, "sh"), _curve(later, "sh"))
    other.close()

    # the exported command reproduces the page's table within 1e-9
    page.click("#export")
    page.wait_for_selector("#export-command", timeout=ANSWER_TIMEOUT_MS)
    command = page.inner_text("#export-command").strip()
    (tmp_path / "raildamp-explore.toml").write_text(page.inner_text("#export-toml"),
                                                    encoding="utf-8")
    argv = shlex.split(command)
    assert argv[:2] == ["raildamp", "sweep"]
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, "-m", "raildamp", *argv[1:]], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    rows = json.loads((tmp_path / "raildamp-explore.json").read_text())["rows"]
    columns = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    laws = list(later["table"])
    for row in law_table(columns, laws):
        shown = later["table"][row["law"]]
        for key, *_ in TABLE_METRICS:
            assert abs(row[key] - shown[key]) <= 1e-9 * abs(shown[key]), (row["law"], key)

    # tune from here: the run's lines stream into the page, its best set moves the sliders
    page.click("#tune-box summary")
    page.fill("#tune-budget", "10")
    page.press("#tune-budget", "Enter")
    page.click("#tune-start")
    page.wait_for_function("() => document.getElementById('tune-log').innerText"
                           ".includes('finished (exit code 0)')", timeout=ANSWER_TIMEOUT_MS)
    log = page.inner_text("#tune-log")
    assert "$ raildamp tune --law sh " in log and "objective_best" in log
    page.click("#tune-apply")
    tuned = _answer(page, after=later["ticket"])
    assert "csky=40000.0" not in tuned["query"]
    page.close()

    # a link to the full vehicle: an alignment at its speed, the critical speed marked
    query = ("law=sh&model=full-lateral&fmin_hz=0.8&fmax_hz=3.0&count=3&duration_s=2.0"
             "&speed_kmh=180.0")
    full, full_errors = _open(browser, url.rstrip("/") + "/?" + query)
    on_full = _answer(full, query_has="model=full-lateral")
    assert set(on_full["table"]) == {"passive", "sh"}
    full.wait_for_function("() => { const g = document.querySelector('#graph-stability "
                           ".js-plotly-plot'); return g && g.data && g.data.some("
                           "t => t.meta === 'critical-passive'); }", timeout=ANSWER_TIMEOUT_MS)
    title = full.evaluate("() => document.querySelector('#graph-stability .js-plotly-plot')"
                          ".layout.title.text")
    assert "linear critical speed" in title and "passive: " in title
    full.close()
    assert errors == [] and other_errors == [] and full_errors == []

    # Ctrl-C stops the server cleanly
    proc.send_signal(signal.SIGINT)
    assert proc.wait(60) == 0
    assert "raildamp explore: stopped" in proc.stderr.read()
