"""The compiled loop's reference-counting flags are stated, not inherited by chance.

numba compiles a function the first time it meets an argument signature, with the flags of
the function that asked for it (``_nrt`` is inherited where a function does not set it), and
keeps that one version for the signature, in memory and in the disk cache. A function that
the reference-count-free loop (``integrator.closed_loop_steps``) calls and that does not set
``_nrt`` would be compiled with or without counting depending on which caller came first: the
loop's speed would depend on what ran before it. Inlined functions (``inline="always"``) take
their caller's flags at each call site and need no statement.
"""

import ast
from pathlib import Path

CORE = Path(__file__).resolve().parent.parent / "src" / "cablerobot" / "core"


def _compiled_functions():
    """name -> (module file, decorator source, function node) of every core njit function."""
    found = {}
    for path in sorted(CORE.glob("*.py")):
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.FunctionDef):
                decorators = " ".join(ast.unparse(d) for d in node.decorator_list)
                if "njit" in decorators:
                    found.setdefault(node.name, (path.name, decorators, node))
    return found


def _reached_from(root, functions):
    """The compiled functions ``root`` calls, directly or not, down to those with
    ``_nrt=True`` (which keep their own counting, and so do the functions they call)."""
    reached, todo = {}, [root]
    while todo:
        name = todo.pop()
        if name in reached or name not in functions:
            continue
        reached[name] = functions[name]
        _, decorators, node = functions[name]
        if "_nrt=True" in decorators:
            continue
        todo += [c.func.id for c in ast.walk(node)
                 if isinstance(c, ast.Call) and isinstance(c.func, ast.Name)]  # fmt: skip
    return reached


def test_every_function_the_loop_calls_states_its_counting():
    functions = _compiled_functions()
    reached = _reached_from("closed_loop_steps", functions)
    # the walk does reach the loop's per-sample calls and the give-way below them
    wanted = {"give_way_general_into", "damped_passes_into", "barrier_rows_into",
              "guard_threat", "distribute_into"}  # fmt: skip
    assert wanted <= set(reached)
    unstated = [f"{module}: {name}" for name, (module, decorators, _) in reached.items()
                if "inline" not in decorators and "_nrt=" not in decorators]  # fmt: skip
    assert not unstated, unstated
    # the only functions in the loop's reach that keep reference counting are the ones that
    # must allocate, and each returns numbers only (see tension_distribution.distribute_into)
    counted = sorted(name for name, (_, d, _) in reached.items() if "_nrt=True" in d)
    assert counted == ["distribute_into"]
