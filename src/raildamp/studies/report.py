"""Write a :class:`~raildamp.studies.reproduce.Reproduction` out: figures, tables, report.

:func:`write_report` writes, into one folder, every file through a temporary file and a
rename (no partial file is ever visible, no temporary file is left behind):

- ``figures/*.png`` and ``figures/*.svg``: the paper's Figs. 2–9, the damping coefficient at
  14.6 Hz (SH vs new SH) and the sensitivity figure;
- ``claims.json`` (the paper's claims), ``sensitivity.json`` (the claims under each
  reading), ``results.csv`` (every figure's data, long format), ``sweeps/<run>.csv`` (all
  metrics of every sweep), ``provenance.json``;
- ``report.md`` and ``report.html`` (one self-contained file, figures embedded as base64 PNG,
  the claims table as ``<table id="claims">``), readable offline.
"""

from __future__ import annotations

from .report_claims import (
    CLAIM_HEADERS as CLAIM_HEADERS,
    claims_markdown as claims_markdown,
    ours_text as ours_text,
    paper_text as paper_text,
)
from .report_document import (
    PAPER as PAPER,
    files_and_provenance as files_and_provenance,
)
from .report_figures import (
    FIGURES as FIGURES,
    GROUPS as GROUPS,
    RESULT_COLUMNS as RESULT_COLUMNS,
)
from .report_write import (
    report_folder as report_folder,
    write_report as write_report,
)

# the modules by job: report_claims (a claim's text and the claims table), report_figures
# (the figures and results.csv), report_document (the report's text), report_write (the
# files)
__all__ = ["write_report", "claims_markdown", "paper_text", "ours_text", "FIGURES",
           "CLAIM_HEADERS", "PAPER", "files_and_provenance", "GROUPS", "RESULT_COLUMNS",
           "report_folder"]
