"""Per-step cost of the avoidance laws on the hard campaign's own three-obstacle cases.

Run: ``python benchmarks/bench_hard_cost.py [--seed S] [--cases N] [--rounds R]``.
``bench_avoidance`` times one scene (the Section 3.2 O1 case with two more obstacles). This
script times the setting of the hard campaign's success target instead: the cases of one
seed that have three obstacles, under the campaign's own settings (Table III, the 0.1 kg
load error, 12 s at 1 ms, and under ``law = "cbf"`` its speed limit, ceiling, refuges and
escapes: the law the campaign runs). Each case is run, through the compiled loop alone (as
``bench_avoidance.loop_only``), as

- ``plain``: its obstacle-free twin under the plain regulator (the baseline of the target);
- ``monitored``: the case's obstacles present, avoidance off (the scene's geometry and the
  clearance logs, no law);
- ``guarded``: the guarded law;
- ``filter``: the barrier filter without refuges (hence without escapes), its speed limit
  and ceiling kept;
- ``campaign``: the barrier filter as the campaign runs it.

``--ring`` runs each through the loop as the campaign's batch calls it
(``run_closed_loop_into`` with one row of logs, reused, and its running extremes:
:func:`cablerobot.core.batch.run_batch`) instead of logs of the whole run allocated at each
call, so that the logs' memory traffic is charged to no variant.

The runs alternate, case by case, in each of ``R`` rounds (``bench_avoidance.median_loop``);
a run's time is its median over the rounds, divided by the samples it logged (a run that stops
early is charged for the steps it made). The summary is the total time over the total samples
of each variant, its ratio to ``plain`` and to ``monitored``, and the spread of the per-case
ratio to ``plain``.
"""

import argparse
import dataclasses
import statistics

from bench_avoidance import loop_args, loop_only, median_loop

from cablerobot import campaign_hard as ch

VARIANTS = ("plain", "monitored", "guarded", "filter", "campaign")


def ring_only(scenario, avoidance):
    """A call of the compiled loop for ``scenario`` as the campaign's batch makes it: one row
    of logs and the running extremes, both made here once and reused at every call."""
    from cablerobot.core import integrator
    from cablerobot.core.logs import extremes_buffers, log_buffers

    args, ci = loop_args(scenario, avoidance)
    logs = log_buffers(1, ci.plant.anchors.shape[0], ci.obstacles.radius.shape[0])
    args = (*args, logs, extremes_buffers())
    return lambda: integrator.run_closed_loop_into(*args)


def case_runs(case, ring=False):
    """The zero-argument compiled runs of one case, in the order of ``VARIANTS`` (``ring``:
    through :func:`ring_only`, else :func:`bench_avoidance.loop_only`)."""
    run = ring_only if ring else loop_only
    sc = ch.case_scenario(case, "cbf")
    no_refuge = sc.with_changes(avoidance=dataclasses.replace(sc.avoidance, refuge_horizon=0.0))
    return [
        run(sc.with_changes(obstacles=()), False),
        run(sc, False),
        run(ch.case_scenario(case, "guarded"), True),
        run(no_refuge, True),
        run(sc, True),
    ]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=4, help="campaign seed (default 4)")
    ap.add_argument("--cases", type=int, default=40, help="cases drawn (default 40)")
    ap.add_argument("--rounds", type=int, default=5, help="rounds per run (default 5)")
    ring_help = "one row of logs, reused, as the campaign's batch runs the loop"
    ap.add_argument("--ring", action="store_true", help=ring_help)
    args = ap.parse_args()
    cases = [c for c in ch.draw_cases(args.cases, seed=args.seed) if len(c.obstacles) == 3]
    runs = [case_runs(c, args.ring) for c in cases]
    samples = [[run()[1] + 1 for run in rs] for rs in runs]  # also compiles or loads the cache
    flat = median_loop([run for rs in runs for run in rs], repeats=args.rounds, warm=False)
    k = len(VARIANTS)
    med = [flat[k * i : k * (i + 1)] for i in range(len(runs))]
    total = [sum(m[v] for m in med) / sum(s[v] for s in samples) for v in range(len(VARIANTS))]
    logs = "one row of logs, reused" if args.ring else "the whole run's logs at each call"
    print(f"seed {args.seed}: {len(cases)} three-obstacle cases of {args.cases}, "
          f"{args.rounds} rounds, the runs alternating; {logs}")  # fmt: skip
    for v, name in enumerate(VARIANTS):
        per_case = [(m[v] / s[v]) / (m[0] / s[0]) for m, s in zip(med, samples, strict=True)]
        mid = statistics.median(per_case)
        print(f"{name:10s} {1e6 * total[v]:.2f} us/step  x{total[v] / total[0]:.3f} of plain, "
              f"x{total[v] / total[1]:.3f} of monitored; per case x{mid:.3f} median, "
              f"x{max(per_case):.3f} largest")  # fmt: skip


if __name__ == "__main__":
    main()
