"""Section 5: the experiment (not implemented yet)."""

from .verdicts import Case, compare


def case_sec5(out):
    return Case(
        "sec5",
        "Section 5 — experiment-like verification (Table VI, Eq. (24)–(25))",
        "Not implemented yet: the experiment-like mode (Table VI motors, 0.1 s / 0.01 s "
        "cascade, sensor sampling) has no scenarios; nothing is compared.",
        [compare("experiment-like runs", None, None, note="not implemented")],
    )
