"""``cablerobot reproduce``: rerun every implemented case of the paper and write a report.

Every number in the report comes from runs made here; the paper's values appear only in the
"paper" column, read from the scenario files' ``[paper]`` tables or stated with the case.
One module per section of the paper (its cases, rows and figures), :mod:`.verdicts` for the
rows and their verdicts, :mod:`.report` for the files written.
"""

import sys
import time
from pathlib import Path

from ..errors import ConfigError
from .report import write_report
from .sec4 import case_sec41, case_sec42
from .sec5 import case_sec5
from .sec31 import case_sec31
from .sec32 import case_sec32
from .sec33 import case_sec33
from .verdicts import DIFFERS, EXPLAINED, NOT_COMPARABLE, REPRODUCED, VERDICTS, Case, Row, compare

__all__ = [
    "CASES",
    "DIFFERS",
    "EXPLAINED",
    "NOT_COMPARABLE",
    "REPRODUCED",
    "VERDICTS",
    "Case",
    "Row",
    "compare",
    "reproduce",
    "write_report",
]

CASES = {
    "sec31": case_sec31,
    "sec32": case_sec32,
    "sec33": case_sec33,
    "sec41": case_sec41,
    "sec42": case_sec42,
    "sec5": case_sec5,
}


def case_keys(only=None):
    """The keys of :data:`CASES` to run: ``only``'s (None or empty: every case).

    Raises
    ------
    ConfigError
        Naming every key of ``only`` that is not a case (an empty name included).
    """
    keys = list(CASES) if not only else list(only)
    unknown = [k for k in keys if k not in CASES]
    if unknown:
        raise ConfigError(f"--only: unknown case(s) {unknown}; choose from {list(CASES)}")
    return keys


def reproduce(out, only=None, progress=True):
    """Run the cases (``only``: keys of :data:`CASES`) and write the report into ``out``
    (created once the cases are known to exist)."""
    keys = case_keys(only)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cases = []
    for i, key in enumerate(keys):
        if progress:
            bar = "#" * i + "." * (len(keys) - i)
            print(f"[{bar}] {i}/{len(keys)} running {key}", file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        case = CASES[key](out)
        case.seconds = round(time.perf_counter() - t0, 2)
        cases.append(case)
    if progress:
        print(f"[{'#' * len(keys)}] {len(keys)}/{len(keys)} done", file=sys.stderr, flush=True)
    write_report(cases, out)
    return cases
