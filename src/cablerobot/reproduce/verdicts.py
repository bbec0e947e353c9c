"""Rows, verdicts and cases of the reproduction report.

A :class:`Row` compares one quantity with the paper. Its verdict: ``reproduced`` only for the
same quantity in the same setting within the tolerance the row states; ``differs`` with the
number and its cause in the note; ``explained`` where the paper contradicts itself (the note
says how); ``not comparable`` where the paper gives no value, or the value is one the project's
own design sets (a margin, a limit).
"""

import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import SlackCableWarning
from ..scenario_file import load_scenario
from ..simulation import simulate

REPRODUCED, DIFFERS, NOT_COMPARABLE = "reproduced", "differs", "not comparable"
#: the paper contradicts itself or its own geometry here: the row says how
EXPLAINED = "explained"
VERDICTS = (REPRODUCED, DIFFERS, EXPLAINED, NOT_COMPARABLE)


@dataclass
class Row:
    """One compared quantity."""

    quantity: str
    paper: object
    value: object
    unit: str = ""
    tolerance: str = ""
    verdict: str = NOT_COMPARABLE
    note: str = ""
    difference: object = None
    headline: bool = False  #: shown in the README's table (generated from the report)


def compare(quantity, paper, value, unit="", tol=None, note="", ok=None, tolerance="",
            headline=False):  # fmt: skip
    """A :class:`Row`; verdict by ``|value − paper| ≤ tol`` or by an explicit ``ok``."""
    diff = None
    if isinstance(paper, bool) or isinstance(value, bool):
        pass
    elif paper is not None and value is not None and np.ndim(paper) == np.ndim(value):
        try:
            diff = (np.asarray(value, float) - np.asarray(paper, float)).round(6).tolist()
        except (TypeError, ValueError):
            diff = None
    if paper is None:
        verdict = NOT_COMPARABLE
    elif ok is not None:
        verdict = REPRODUCED if ok else DIFFERS
    elif tol is not None:
        d = np.abs(np.asarray(value, float) - np.asarray(paper, float))
        verdict = REPRODUCED if np.all(d <= tol) else DIFFERS
        tolerance = tolerance or f"±{tol:g} {unit}".strip()
    else:
        verdict = NOT_COMPARABLE
    return Row(quantity, paper, value, unit, tolerance, verdict, note, diff, headline)


@dataclass
class Case:
    """One case of the paper: its setting, compared rows and figures."""

    key: str
    title: str
    setting: str
    rows: list = field(default_factory=list)
    figures: list = field(default_factory=list)  # (caption, file name)
    animation: str | None = None
    seconds: float = 0.0
    replays: list = field(default_factory=list)  #: HTML fragments for report.html only


def rounded(x, n=4):
    """``x`` rounded to ``n`` decimals as a list (None stays None)."""
    return None if x is None else (np.round(np.asarray(x, float), n).tolist())


def sim(scenario, **kw):
    """A scenario (bundled name or :class:`~cablerobot.scenario.Scenario`) and its run, with
    slack warnings silenced (the report lists them)."""
    sc = load_scenario(scenario) if isinstance(scenario, str) else scenario
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SlackCableWarning)
        return sc, simulate(sc, warn=False, **kw)
