"""Open report.html in a real headless browser: every image loads, the main table is there
(the reproduction's claims table, the robustness report's summary table).

Needs Debian's ``chromium`` (``.ci/run`` installs it). Skipped when it is missing, except
under CI (``CI=true``), where a missing browser is a failure.
"""

from __future__ import annotations

import re
import subprocess
import tempfile
from pathlib import Path

import pytest

from raildamp.studies.claims import CLAIMS
from raildamp.studies.report import FIGURES, write_report
from raildamp.studies.reproduce import DEFAULT_VARIANTS, StudySettings, run_reproduction
from browser import chromium

pytestmark = pytest.mark.browser

TINY_GRID = (0.3, 0.6, 0.9, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.2, 2.5, 3.0, 4.0,
             5.0, 6.2, 6.6, 7.0, 10.0, 14.0, 14.6, 16.0, 20.0)

#: Appended to a copy of the report: after "load", count the images that decoded and the rows
#: of the table TABLE_ID, and leave the counts in the DOM for --dump-dom.
PROBE = """<script>
window.addEventListener("load", function () {
  var imgs = document.images, ok = 0;
  for (var i = 0; i < imgs.length; i++) {
    if (imgs[i].complete && imgs[i].naturalWidth > 0 && imgs[i].naturalHeight > 0) ok++;
  }
  var m = document.createElement("div");
  m.id = "raildamp-probe";
  m.setAttribute("data-images", imgs.length);
  m.setAttribute("data-loaded", ok);
  var t = document.getElementById("TABLE_ID");
  m.setAttribute("data-table", t && t.tagName === "TABLE" ? "yes" : "no");
  m.setAttribute("data-rows", t ? t.querySelectorAll("tbody tr").length : 0);
  document.body.appendChild(m);
});
</script>"""


def _open(browser: str, report: Path, table_id: str, scratch: Path) -> dict[str, str]:
    """Load ``report`` (with the probe) in headless chromium; the probe's counts."""
    html = report.read_text("utf-8")
    probe_page = scratch / "probe.html"
    probe = PROBE.replace("TABLE_ID", table_id)
    probe_page.write_text(html.replace("</body>", probe + "\n</body>"), encoding="utf-8")
    with tempfile.TemporaryDirectory() as profile:
        proc = subprocess.run(
            [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", "--disable-dev-shm-usage", f"--user-data-dir={profile}",
             "--virtual-time-budget=10000", "--dump-dom", probe_page.as_uri()],
            capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stderr[-2000:]
    m = re.search(r'<div id="raildamp-probe"([^>]*)>', proc.stdout)
    assert m, "the probe did not run: " + proc.stdout[-500:] + proc.stderr[-1000:]
    return dict(re.findall(r'data-([a-z-]+)="([^"]*)"', m.group(1)))


def test_report_opens_in_headless_chromium(tmp_path):
    browser = chromium()
    settings = StudySettings(mode="custom", frequency_hz=TINY_GRID, duration=10.0,
                             variants=(DEFAULT_VARIANTS[0], DEFAULT_VARIANTS[3]),
                             history_window_s=0.2)
    repro = run_reproduction(settings=settings)
    out = tmp_path / "report"
    write_report(repro, out, formats=("png",))
    attrs = _open(browser, out / "report.html", "claims", tmp_path)
    assert int(attrs["images"]) == len(FIGURES)
    assert attrs["loaded"] == attrs["images"]
    assert attrs["table"] == "yes"
    assert int(attrs["rows"]) == len(CLAIMS)


def test_robustness_report_opens_in_headless_chromium(tmp_path):
    from raildamp.studies.robustness import (RobustnessSettings, run_robustness,
                                             standard_chains)
    from raildamp.studies.robustness_report import FIGURES as ROBUSTNESS_FIGURES
    from raildamp.studies.robustness_report import write_robustness_report

    browser = chromium()
    chains = standard_chains(["ideal", "lag-5ms", "lag-20ms"], ["perfect"])
    study = run_robustness(RobustnessSettings(
        mode="custom", chains=chains, frequency_hz=(1.5, 6.6, 14.6), duration=4.0,
        ride_duration=12.0, ride_settle=2.0))
    out = tmp_path / "robustness"
    write_robustness_report(study, out, formats=("png",))
    attrs = _open(browser, out / "report.html", "summary", tmp_path)
    assert int(attrs["images"]) == len(ROBUSTNESS_FIGURES) - 1  # no sensor chain: no 2nd
    assert attrs["loaded"] == attrs["images"]
    assert attrs["table"] == "yes"
    assert int(attrs["rows"]) == 1 + len(chains)  # the paper's row, then one per chain
