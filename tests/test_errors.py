import copy
import math
import tomllib

import numpy as np
import pytest

import cablerobot as cr
from cablerobot.presets import resolve
from cablerobot.robot_file import robot_from_dict
from cablerobot.scenario_file import scenario_from_dict


def _load(kind, name):
    with resolve(name, kind).open("rb") as fh:
        return tomllib.load(fh)


ROBOT = _load("robots", "icasbot")
SCEN = _load("scenarios", "sec31-qz50")


def robot_with(edit):
    d = copy.deepcopy(ROBOT)
    edit(d)
    return robot_from_dict(d, "test.toml")


def scenario_with(edit):
    d = copy.deepcopy(SCEN)
    edit(d)
    return scenario_from_dict(d, "test.toml")


def test_bundled_files_load():
    assert cr.load_robot("icasbot").n_cables == 6
    assert cr.load_scenario("sec31-qz5").regulator.q_pos[2] == 5.0


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda d: d["end_effector"].pop("mass"), r"end_effector\.mass: required field is missing"),
        (lambda d: d["drums"].update(radus=1.0), r"\[?drums\]?.*unknown field.*'radus'"),
        (lambda d: d.update(colour="red"), r"unknown field.*'colour'"),
        (lambda d: d["cables"].update(anchors=[[0, 0]] * 6), r"cables\.anchors: expected shape"),
        (lambda d: d["cables"].update(attachments=d["cables"]["attachments"][:5]), "attachments"),
        (lambda d: d["end_effector"].update(mass=math.nan), r"end_effector\.mass: .*non-finite"),
        (lambda d: d["end_effector"].update(mass=-1.0), r"end_effector\.mass: must be positive"),
        (lambda d: d["end_effector"].update(mass=0.0), r"end_effector\.mass: must be positive"),
        (
            lambda d: d["end_effector"].update(inertia=[[1, 0, 0], [0, -1, 0], [0, 0, 1]]),
            "inertia: must be positive definite",
        ),
        (
            lambda d: d["end_effector"].update(inertia=[[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]),
            "inertia: must be symmetric",
        ),
        (
            lambda d: d["end_effector"].update(inertia=[[1, 0, 0], [0, 1, 0], [0, 0, 2.01]]),
            r"inertia: principal moments .* break the triangle inequality",
        ),
        (lambda d: d["drums"].update(radius=[0.015] * 5), r"drums\.radius: expected shape \(6,\)"),
        (lambda d: d["motors"].update(stall_torque="big"), r"motors\.stall_torque"),
        (lambda d: d.update(gravity=[0, 0, math.inf]), r"gravity: .*non-finite"),
    ],
)
def test_bad_robot_fields_are_named(edit, match):
    with pytest.raises(cr.ConfigError, match=match):
        robot_with(edit)


def test_one_number_serves_every_cable_for_the_drums_and_motors():
    robot = cr.load_robot("icasbot")
    fields = ("drum_radius", "drum_inertia", "viscous_friction", "stall_torque", "no_load_speed")
    one = robot.with_changes(**{f: 0.5 for f in fields})
    each = robot.with_changes(**{f: [0.5] * 6 for f in fields})
    for f in fields:
        np.testing.assert_array_equal(getattr(one, f), getattr(each, f))
        assert getattr(one, f).shape == (6,)
    with pytest.raises(cr.ConfigError, match=r"^drum_radius: must be positive, got -1.0"):
        robot.with_changes(drum_radius=-1.0)
    with pytest.raises(cr.ConfigError, match=r"^stall_torque: expected a number"):
        robot.with_changes(stall_torque=True)


def test_a_flat_plate_inertia_is_on_the_triangle_bound_and_accepted():
    # I_zz = I_xx + I_yy exactly (ICaSbot's plate too), rotated so that eigvalsh rounds
    c, s = np.cos(0.3), np.sin(0.3)
    Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    inertia = Rz @ np.diag([0.7, 1.3, 2.0]) @ Rz.T
    robot = robot_with(lambda d: d["end_effector"].update(inertia=inertia.tolist()))
    assert np.allclose(np.linalg.eigvalsh(robot.inertia), [0.7, 1.3, 2.0])


def test_coincident_anchors_make_a_singular_jacobian():
    def edit(d):
        d["cables"]["anchors"] = [[0.3, -0.5, 0.0]] * 6  # every cable from one point

    with pytest.raises(cr.ConfigError, match="Jacobian is singular"):
        robot_with(edit)


def test_duplicate_cable_is_named():
    def edit(d):
        d["cables"]["anchors"][1] = d["cables"]["anchors"][0]
        d["cables"]["attachments"][1] = d["cables"]["attachments"][0]

    with pytest.raises(cr.ConfigError, match="cables 1 and 2"):
        robot_with(edit)


def test_malformed_toml_names_the_file(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text("name = \n")
    with pytest.raises(cr.ConfigError, match=r"broken\.toml: not valid TOML"):
        cr.load_robot(p)
    with pytest.raises(cr.ConfigError, match="neither a bundled robot"):
        cr.load_robot("no-such-robot")


def test_goal_with_negative_static_tension_is_rejected():
    # above the anchor plane (z < 0 with z down) the cables would have to push
    with pytest.raises(
        cr.WrenchInfeasibleError,
        match=r"goal: statically infeasible: static tension of cable \d+ is -",
    ):
        scenario_with(lambda d: d["motion"].update(goal=[0.0, 0.0, -0.1, 0, 0, 0]))


def test_goal_far_outside_the_base_is_rejected():
    with pytest.raises(cr.WrenchInfeasibleError, match="goal: statically infeasible: static"):
        scenario_with(lambda d: d["motion"].update(goal=[1.5, 0.0, 0.3, 0, 0, 0]))


@pytest.mark.parametrize(
    "edit, exc, match",
    [
        (lambda d: d["motion"].pop("goal"), cr.ConfigError, r"motion\.goal: required"),
        (lambda d: d["motion"].update(goal=[0, 0, 0.1]), cr.ConfigError, r"goal: expected shape"),
        (lambda d: d["motion"].update(start=[0, 0, math.nan, 0, 0, 0]), cr.ConfigError, "start"),
        (lambda d: d["motion"].update(durration=3), cr.ConfigError, "unknown field.*durration"),
        (lambda d: d["motion"].update(duration=-1.0), cr.ConfigError, "duration: must be positive"),
        (lambda d: d["motion"].update(control_period=0.0015), cr.ConfigError, "whole multiple"),
        (lambda d: d["controller"].update(type="mpc"), cr.ConfigError, r"controller\.type"),
        (lambda d: d["controller"].update(q_pos=[1, 2]), cr.ConfigError, r"controller\.q_pos"),
        (lambda d: d["payload"].update(plant=-2.0), cr.ConfigError, "payload: must be non-neg"),
        (lambda d: d["motion"].update(goal=[0, 0, 0.3, 0, 1.5708, 0]), cr.PoseError, "singular"),
    ],
)
def test_bad_scenario_fields_are_named(edit, exc, match):
    with pytest.raises(exc, match=match):
        scenario_with(edit)


def test_changing_the_cable_count_names_the_arrays_left_behind():
    robot = cr.load_robot("icasbot")
    arrays = dict(
        anchors=np.vstack([robot.anchors, robot.anchors[:2]]),
        attachments=np.vstack([robot.attachments, 0.5 * robot.attachments[2:4]]),
        drum_radius=np.full(8, 0.015),
        drum_inertia=np.full(8, 8e-4),
        viscous_friction=np.full(8, 0.01),
        stall_torque=np.full(8, 0.75),
        no_load_speed=np.full(8, 30.0),
    )
    with pytest.raises(cr.ConfigError, match=r"t_min: expected shape \(8,\), got shape \(6,\)"):
        robot.with_changes(**arrays)
    eight = robot.with_changes(**arrays, t_min=0.0, t_max=np.inf)
    assert eight.jacobian(eight.home_pose).shape == (8, 6)  # the model takes any n
    sc = cr.load_scenario("sec31-qz50").with_changes(robot=eight)
    assert sc.distribution_method() == "qp"  # eight cables: the tension distribution


def test_bad_arguments_to_model_functions():
    robot = cr.load_robot("icasbot")
    with pytest.raises(cr.ConfigError, match=r"X: expected shape \(6,\)"):
        robot.jacobian([0, 0, 0.3])
    with pytest.raises(cr.ConfigError, match=r"T: .*non-finite"):
        robot.forward_dynamics(robot.home_pose, np.zeros(6), [np.nan] * 6)
    with pytest.raises(cr.ConfigError, match="payload: must be non-negative"):
        robot.static_tensions(robot.home_pose, payload=-1)
    # a NaN speed gave NaN bounds, silently
    with pytest.raises(cr.ConfigError, match="omega: contains a non-finite value"):
        robot.torque_envelope([np.nan] * 6)
    with pytest.raises(cr.ConfigError, match=r"omega: expected drum speeds of shape \(\.\.\., 6\)"):
        robot.torque_envelope([1.0, 2.0])


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("mass = 1.09", "mas = 1.09", r"end_effector.mass: required field is missing \(the table "
         r"has 'mas': a typo\?\)"),
        ("mass = 1.09", 'mass = "1_000"', r"end_effector.mass: expected numbers .* got '1_000'"),
        ("radius = 0.0981495458", "radius = true", r"end_effector.radius: expected a number"),
        ("inertia = [[0.0018, 0.0, 0.0]", "inertia = [[true, 0.0, 0.0]",
         r"end_effector.inertia: expected numbers .* got True"),
        ("[drums]", "[drums]\nradiuss = 0.1", r"unknown field\(s\) 'radiuss' \(did you mean "
         r"'radius'\?\)"),
    ],
)  # fmt: skip
def test_file_typos_and_wrong_types_name_the_field(tmp_path, old, new, message):
    text = cr.presets.resolve("icasbot", "robots").read_text()
    assert old in text
    p = tmp_path / "robot.toml"
    p.write_text(text.replace(old, new, 1))
    with pytest.raises(cr.ConfigError, match=message):
        cr.load_robot(p)


def test_a_file_that_is_not_utf8_is_a_clear_error(tmp_path):
    p = tmp_path / "latin1.toml"
    p.write_bytes('name = "caf\xe9"\n'.encode("latin-1"))
    with pytest.raises(cr.ConfigError, match="not UTF-8 text"):
        cr.load_robot(p)


def test_a_control_period_longer_than_the_run_is_refused():
    sc = cr.load_scenario("sec31-qz50")
    with pytest.raises(cr.ConfigError, match=r"control_period: .* longer than the run"):
        sc.with_changes(duration=0.05, control_period=0.1)


def test_runs_that_cannot_start_or_would_not_fit_are_clear_errors():
    sc = cr.load_scenario("sec31-qz50")
    with pytest.raises(cr.SimulationError, match="cannot take its first sample"):
        cr.simulate(sc.with_changes(robot=sc.robot.with_changes(drum_radius=np.full(6, 1e-320))))
    with pytest.raises(cr.ConfigError, match=r"goal: angles .* beyond"):
        sc.with_changes(goal=[0, 0, 0.1, 0, 0, 1e308])
    with pytest.raises(cr.ConfigError, match=r"duration: .* GiB of logs"):
        sc.with_changes(duration=1e7)


def test_a_divergence_is_not_called_a_singularity():
    import warnings

    warnings.simplefilter("ignore")
    sc = cr.load_scenario("sec31-qz50")
    r = cr.simulate(sc, payload=1e9)
    assert r.summary["status"] == "diverged" and "jumped" in r.summary["message"]
    assert np.abs(r.X[:, 4]).max() < 0.1  # the logged pitch never came near π/2


def test_the_public_api_is_typed():
    """Every public function and method exported by the package annotates its parameters and
    return (the names resolve: no stale hint)."""
    import inspect
    import typing

    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike

    import cablerobot as cr

    # names imported for type checkers only (under TYPE_CHECKING)
    from cablerobot.engine import Engine

    ns = {"Scenario": cr.Scenario, "pd": pd, "Axes": Axes, "Figure": Figure,
          "ArrayLike": ArrayLike, "Engine": Engine}  # fmt: skip

    def check(fn, where):
        sig = inspect.signature(fn)
        hints = typing.get_type_hints(fn, localns=ns)
        for name, p in sig.parameters.items():
            if name in ("self", "cls") or p.kind in (p.VAR_KEYWORD, p.VAR_POSITIONAL):
                continue
            assert name in hints, f"{where}: parameter {name} has no type hint"
        assert "return" in hints, f"{where}: no return type"

    for name in cr.__all__:
        obj = getattr(cr, name)
        if inspect.isfunction(obj):
            check(inspect.unwrap(obj), name)
    for cls in (cr.Robot, cr.Result, cr.Scenario, cr.LQRSettings, cr.PDSettings):
        for name, member in vars(cls).items():
            if name.startswith("_"):
                continue
            fn = member.fget if isinstance(member, property) else member
            if inspect.isfunction(fn):
                check(fn, f"{cls.__name__}.{name}")


@pytest.mark.parametrize("seed", [-1, 1.5, "one", True])
def test_a_seed_numpy_refuses_names_the_seed(seed):
    from cablerobot import campaign, campaign_hard, campaign_robot

    for draw in (campaign.draw_cases, campaign_hard.draw_cases):
        with pytest.raises(cr.ConfigError, match=r"^seed: expected a non-negative integer"):
            draw(1, seed=seed)
    settings = campaign_robot.RobotCampaign(cr.load_robot("icasbot"))
    with pytest.raises(cr.ConfigError, match=r"^seed: expected a non-negative integer"):
        campaign_robot.draw_cases(1, settings, seed=seed)


@pytest.mark.parametrize(("kwargs", "name"), [({"avoidance": "off"}, "avoidance"),
                                              ({"warn": 0}, "warn")])  # fmt: skip
def test_a_switch_of_simulate_that_is_not_a_bool_is_refused(kwargs, name):
    # "off" is a true string: it ran the avoidance it was meant to turn off
    sc = cr.load_scenario("sec32-ee-o1")
    with pytest.raises(cr.ConfigError, match=rf"^{name}: expected True or False, got"):
        cr.simulate(sc, **kwargs)


@pytest.mark.parametrize("key", ["end_effector", "cables", "escape", "slide_hand"])
def test_an_avoidance_switch_that_is_not_a_bool_is_refused(key):
    # end_effector="no" is a true string: it left the end-effector's terms on
    from cablerobot.obstacles import AvoidanceSettings

    weights = cr.LQRSettings(q_pos=1.0, q_vel=1.0, r=1.0)
    with pytest.raises(cr.ConfigError, match=rf"^{key}: must be true or false, got 'no'"):
        AvoidanceSettings(safety_radius=0.2, alpha=1.0, weights=weights, law="cbf", **{key: "no"})


@pytest.mark.parametrize("call", [cr.simulate, cr.dlcc, cr.optimize_gains])
def test_a_scenario_name_where_a_scenario_is_wanted_is_refused(call):
    # it raised AttributeError from deep inside ('str' object has no attribute ...)
    with pytest.raises(cr.ConfigError, match=r"^scenario: expected a Scenario .*'sec31-qz5'"):
        call("sec31-qz5")


@pytest.mark.parametrize(("changes", "match"), [
    ({"robot": "icasbot"}, r"^robot: expected a Robot .*'icasbot'"),
    ({"obstacles": 5}, r"^obstacles: expected a tuple or list of Obstacle, got 5"),
])  # fmt: skip
def test_a_scenario_field_of_the_wrong_kind_is_named(changes, match):
    sc = cr.load_scenario("sec31-qz5")
    with pytest.raises(cr.ConfigError, match=match):
        sc.with_changes(**changes)


def test_a_grid_orientation_at_the_pitch_singularity_names_the_orientation():
    from cablerobot.workspace import grid_poses

    with pytest.raises(cr.PoseError, match=r"^orientation: pitch θ = 1.5708 rad"):
        grid_poses(cr.load_robot("icasbot"), [0.0], [0.0], [0.3], orientation=(0, 1.5708, 0))


def test_an_unknown_field_of_with_changes_names_it_and_the_nearest():
    sc = cr.load_scenario("sec31-qz5")
    with pytest.raises(cr.ConfigError, match=r"^Scenario.with_changes: unknown field\(s\) "
                       r"'paylod' \(did you mean 'payload'\?\)"):  # fmt: skip
        sc.with_changes(paylod=2.0)
    with pytest.raises(cr.ConfigError, match=r"^Robot.with_changes: unknown field\(s\) 'mas' "
                       r"\(did you mean 'mass'\?\), 'colour'$"):  # fmt: skip
        sc.robot.with_changes(mas=2.0, colour="red")
    assert sc.with_changes(payload=2.0).payload == 2.0  # a known field still replaces


@pytest.mark.parametrize(
    ("load", "what"), [(cr.load_robot, "robot"), (cr.load_scenario, "scenario")]
)
def test_a_name_that_is_neither_a_string_nor_a_path_is_named(load, what):
    # load_robot(5) raised pathlib's TypeError; load_scenario(None) looked for a file "None"
    for bad in (5, None):
        with pytest.raises(cr.ConfigError, match=rf"^{what}: expected a bundled name or a path"):
            load(bad)
