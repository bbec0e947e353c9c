"""Robots other than ICaSbot: 6, 7 and 8 cables, tension limits, CASPR files, bad input."""

from pathlib import Path

import numpy as np
import pytest

import cablerobot as cr
from cablerobot.caspr_file import caspr_rotation, load_caspr, pose_from_caspr
from cablerobot.core.rotation import rotation_matrix
from cablerobot.robot import Robot

DATA = Path(__file__).parent / "data" / "caspr"
PRESETS = ("cogiro", "ipanema1", "robocrane")


@pytest.fixture(scope="module")
def runs():
    return {name: cr.simulate(cr.load_scenario(f"{name}-regulation")) for name in PRESETS}


@pytest.mark.parametrize("name", PRESETS)
def test_bundled_robot_regulates_within_its_tension_limits(runs, name):
    r = runs[name]
    robot = cr.load_robot(name)
    assert r.summary["status"] == "ok"
    assert r.summary["final_position_error_norm"] < 1e-3
    for T in (r.tensions, r.tensions_cmd):
        assert np.all(T >= robot.t_min - 1e-9) and np.all(T <= robot.t_max + 1e-9)
    assert r.summary["wrench_infeasible"]["samples"] == 0
    assert r.tensions.shape[1] == robot.n_cables


@pytest.mark.parametrize("name", ("cogiro", "ipanema1"))
def test_redundant_robot_on_the_mujoco_plant(name):
    from cablerobot import mujoco_validation as mv

    sc = cr.load_scenario(f"{name}-regulation")
    _, X, _, T = mv.simulate(sc)
    assert np.linalg.norm(X[-1, :3] - sc.goal[:3]) < 1e-3
    assert np.all(T >= sc.robot.t_min - 1e-9) and np.all(T <= sc.robot.t_max + 1e-9)


def test_seven_cables_regulate():
    base = cr.load_robot("ipanema1")
    keep = [0, 1, 2, 3, 4, 5, 6]
    robot = base.with_changes(
        anchors=base.anchors[keep], attachments=base.attachments[keep],
        drum_radius=base.drum_radius[keep], drum_inertia=base.drum_inertia[keep],
        viscous_friction=base.viscous_friction[keep], stall_torque=base.stall_torque[keep],
        no_load_speed=base.no_load_speed[keep], t_min=base.t_min[keep], t_max=base.t_max[keep],
    )  # fmt: skip
    sc = cr.load_scenario("ipanema1-regulation").with_changes(robot=robot)
    r = cr.simulate(sc)
    assert r.tensions.shape[1] == 7
    assert r.summary["final_position_error_norm"] < 1e-3
    assert r.tensions_cmd.min() >= -1e-9 and r.tensions_cmd.max() <= 720 + 1e-9


def test_fewer_than_six_cables_is_refused_with_the_reason():
    base = cr.load_robot("ipanema1")
    keep = [0, 1, 2, 3]
    robot = base.with_changes(
        anchors=base.anchors[keep], attachments=base.attachments[keep],
        drum_radius=base.drum_radius[keep], drum_inertia=base.drum_inertia[keep],
        viscous_friction=base.viscous_friction[keep], stall_torque=base.stall_torque[keep],
        no_load_speed=base.no_load_speed[keep], t_min=0.0, t_max=720.0,
    )  # fmt: skip
    with pytest.raises(
        cr.ControllerError, match=r"4 cables give S_J rank 4 < 6.*cannot control 2 DOF"
    ):
        cr.load_scenario("ipanema1-regulation").with_changes(robot=robot)


# -- CASPR files ------------------------------------------------------------------------------


@pytest.mark.parametrize(("folder", "preset"), [("CoGiRo", "cogiro"), ("IPAnema_1", "ipanema1")])
def test_caspr_model_reads_as_the_preset(folder, preset):
    xml = cr.load_robot(DATA / folder / f"{folder}_cables.xml")
    toml = cr.load_robot(preset)
    for key in ("anchors", "attachments", "inertia", "gravity", "home_pose", "t_min", "t_max",
                "com_offset"):  # fmt: skip
        np.testing.assert_allclose(getattr(xml, key), getattr(toml, key), atol=1e-12, err_msg=key)
    assert xml.mass == toml.mass
    X = toml.home_pose + np.array([0.1, -0.05, 0.1, 0.05, -0.03, 0.1])
    np.testing.assert_allclose(xml.cable_lengths(X), toml.cable_lengths(X), atol=1e-12)


def test_caspr_pose_maps_euler_xyz_to_our_zyx():
    rng = np.random.default_rng(4)
    com = np.array([-0.034, -0.013, 0.264])
    for _ in range(20):
        q = np.r_[rng.normal(size=3), rng.uniform(-1.2, 1.2, 3)]
        X = pose_from_caspr(q, com)
        R = caspr_rotation(*q[3:])
        np.testing.assert_allclose(rotation_matrix(X[3:]), R, atol=1e-12)
        np.testing.assert_allclose(X[:3], q[:3] + R @ com, atol=1e-12)
        # a cable attachment given in CASPR's joint frame lands where CASPR puts it
        b_joint = np.array([0.5032, -0.4928, 0.0])
        np.testing.assert_allclose(X[:3] + rotation_matrix(X[3:]) @ (b_joint - com),
                                   q[:3] + R @ b_joint, atol=1e-12)  # fmt: skip


def test_an_older_caspr_file_with_joint_type_and_no_q_initial_reads(tmp_path):
    # CASPR's earlier files name the joint in a <joint_type> element and give no initial pose
    text = (DATA / "CoGiRo" / "CoGiRo_bodies.xml").read_text()
    old = '<joint type="SPATIAL_EULER_XYZ" q_initial="0 0 2.0 0 0 0"/>'
    assert old in text
    (tmp_path / "Old_bodies.xml").write_text(
        text.replace(old, "<joint_type>SPATIAL_EULER_XYZ</joint_type>")
    )
    (tmp_path / "Old_cables.xml").write_text((DATA / "CoGiRo" / "CoGiRo_cables.xml").read_text())
    old_robot, new_robot = cr.load_robot(tmp_path), cr.load_robot(DATA / "CoGiRo")
    np.testing.assert_array_equal(old_robot.attachments, new_robot.attachments)
    # q = 0: the centre of mass sits at com_location, the platform level
    np.testing.assert_allclose(old_robot.home_pose, [-0.034, -0.013, 0.264, 0, 0, 0], atol=1e-15)
    (tmp_path / "Old_bodies.xml").write_text(
        text.replace(old, "<joint_type>SPATIAL_EULER_ZYX</joint_type>")
    )
    with pytest.raises(cr.ConfigError, match=r"Old_bodies.xml: joint type must be "
                       r"SPATIAL_EULER_XYZ, got 'SPATIAL_EULER_ZYX'"):  # fmt: skip
        cr.load_robot(tmp_path)


def test_caspr_file_with_a_missing_cable_end_is_an_error(tmp_path):
    text = (DATA / "CoGiRo" / "CoGiRo_cables.xml").read_text()
    first_end = text.index("<attachment>", text.index("<attachment>") + 1)  # cable 1's link 1
    cut = text[:first_end] + text[text.index("</attachment>", first_end) + len("</attachment>") :]
    (tmp_path / "Bad_cables.xml").write_text(cut)
    (tmp_path / "Bad_bodies.xml").write_text((DATA / "CoGiRo" / "CoGiRo_bodies.xml").read_text())
    missing = r"Bad_cables.xml: cable 1 .*one on link 1, got links \['0'\]"
    with pytest.raises(cr.ConfigError, match=missing):
        cr.load_robot(tmp_path / "Bad_cables.xml")
    (tmp_path / "Bad_bodies.xml").unlink()
    with pytest.raises(cr.ConfigError, match=r"needs Bad_bodies\.xml"):
        cr.load_robot(tmp_path / "Bad_cables.xml")


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        # a spring cable (CASPR's cable_linear_spring) read as an ideal one would be another robot
        (
            "<cable_ideal ",
            "<cable_linear_spring ",
            r"cable 1 .*only cable_ideal cables are read, "
            r"got <cable_linear_spring>",
        ),
        # a rotating pulley at the base (CASPR's base_rotating_pulley) moves the cable's exit
        (
            "<attachment>",
            "<base_rotating_pulley>",
            r"cable 1 .*only fixed attachments are read.*"
            r"got <base_rotating_pulley>",
        ),
        # a second base point: a cable routed through a via point
        (
            "<link>1</link>",
            "<link>0</link>",
            r"cable 1 .*more than one attachment on link 0 "
            r"\(via points are not read\)",
        ),
    ],
)
def test_caspr_cables_other_than_two_point_ideal_ones_are_refused(tmp_path, old, new, message):
    text = (DATA / "CoGiRo" / "CoGiRo_cables.xml").read_text()
    assert old in text
    closing = {"<cable_ideal ": ("</cable_ideal>", "</cable_linear_spring>"),
               "<attachment>": ("</attachment>", "</base_rotating_pulley>")}  # fmt: skip
    bad = text.replace(old, new, 1)
    if old in closing:
        bad = bad.replace(*closing[old], 1)
    (tmp_path / "Bad_cables.xml").write_text(bad)
    (tmp_path / "Bad_bodies.xml").write_text((DATA / "CoGiRo" / "CoGiRo_bodies.xml").read_text())
    with pytest.raises(cr.ConfigError, match=r"Bad_cables.xml: " + message):
        cr.load_robot(tmp_path)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("<mass>150</mass>", "<mass>-150</mass>", r"mass: must be positive, got -150"),
        ("<Izz>22.5</Izz>", "<Izz>40</Izz>", r"inertia: principal moments .* triangle"),
        ("<mass>150</mass>", "<mass>heavy</mass>", r"physical/mass: expected 1 number, got"),
    ],
)
def test_a_bad_platform_in_a_caspr_model_names_the_bodies_file(tmp_path, old, new, message):
    # the platform's errors named the cables file, where the Robot was made
    text = (DATA / "CAROCA" / "CAROCA_bodies.xml").read_text()
    assert old in text
    (tmp_path / "Bad_bodies.xml").write_text(text.replace(old, new, 1))
    (tmp_path / "Bad_cables.xml").write_text((DATA / "CAROCA" / "CAROCA_cables.xml").read_text())
    with pytest.raises(cr.ConfigError, match=r"Bad_bodies\.xml: " + message):
        cr.load_robot(tmp_path)


def test_a_caspr_robot_no_preset_is_built_from_reads_and_holds_its_platform():
    caroca = cr.load_robot(DATA / "CAROCA")  # its default cable set, "original"
    assert caroca.n_cables == 8 and caroca.mass == 150.0
    np.testing.assert_array_equal(caroca.home_pose, [0, 0, 1, 0, 0, 0])  # q_initial, com at 0
    # hand-checked at rest: the cables' vertical pulls carry the weight, the horizontal cancel
    T = caroca.static_tensions(caroca.home_pose)
    unit = caroca.anchors - caroca.home_pose[:3] - caroca.attachments  # level platform: R = I
    unit /= np.linalg.norm(unit, axis=1, keepdims=True)
    np.testing.assert_allclose(unit.T @ T, [0, 0, 150.0 * 9.81], rtol=1e-12, atol=1e-9)
    assert np.all(T > 0) and np.all(T <= caroca.t_max)
    gazebo = load_caspr(DATA / "CAROCA", cable_set="gazebo_sim")
    assert gazebo.n_cables == 8 and np.abs(gazebo.anchors).max() == 3.5
    # the third set winds over rotating pulleys, whose exit point moves: refused, named
    with pytest.raises(cr.ConfigError, match=r"cable 1 \(1\): only fixed attachments are "
                       r"read .*got <base_rotating_pulley>"):  # fmt: skip
        load_caspr(DATA / "CAROCA", cable_set="with_rotating_pulleys")


# -- tension limits: bad input -------------------------------------------------------------


def _robot_file(tmp_path, extra):
    text = cr.presets.resolve("ipanema1", "robots").read_text()
    text = text.replace("t_min = 0", "# t_min").replace("t_max = 720", "# t_max")
    text = text.replace("[drums]", extra + "\n[drums]")
    p = tmp_path / "robot.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ("t_min = 10.0\nt_max = 5.0", r"t_min: 10 N is above t_max 5 N for cable 1"),
        ("t_min = -1.0", r"t_min: must be finite and non-negative"),
        ("t_min = [0, 0, 0]", r"t_min: expected one number or 8"),
        ("t_max = true", r"t_max: expected numbers"),
    ],
)
def test_bad_tension_limits_name_the_field(tmp_path, extra, message):
    with pytest.raises(cr.ConfigError, match=message):
        cr.load_robot(_robot_file(tmp_path, extra))


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ("t_ref = 800.0", r"t_ref: 800 N lies outside cable 1's limits \[0, 720\] N"),
        ("t_ref = [1, 2]", r"t_ref: expected one number or 8"),
        ("t_ref = inf", r"t_ref: must be finite and non-negative"),
    ],
)
def test_a_bad_reference_tension_names_the_field(tmp_path, extra, message):
    with pytest.raises(cr.ConfigError, match=message):
        cr.load_robot(_robot_file(tmp_path, "t_min = 0.0\nt_max = 720.0\n" + extra))


def test_the_reference_tension_is_the_one_the_distribution_stays_nearest_to(tmp_path):
    robot = cr.load_robot(_robot_file(tmp_path, "t_min = 0.0\nt_max = 720.0\nt_ref = 150.0"))
    assert robot.with_changes(t_ref=None).reference_tension().tolist() == [360.0] * 8
    np.testing.assert_array_equal(robot.reference_tension(), np.full(8, 150.0))
    # oracle: with no limit active the QP's answer is the reference's least-norm correction,
    # T = T_ref + A⁺(b − A T_ref), A = S_Jᵀ, b = −w (w the static wrench)
    X = robot.home_pose + np.array([0.1, -0.05, 0.1, 0.02, -0.01, 0.03])
    A, b = robot.jacobian(X).T, -robot.gravity_force(0.0)
    ref = robot.reference_tension()
    expected = ref + np.linalg.pinv(A) @ (b - A @ ref)
    assert expected.min() > 0.0  # (the oracle's premise: no cable at a limit)
    np.testing.assert_allclose(robot.static_tensions(X), expected, rtol=1e-9, atol=1e-9)
    assert np.linalg.norm(robot.static_tensions(X)) < np.linalg.norm(
        robot.with_changes(t_ref=None).static_tensions(X)
    )
    # a lower reference puts some cables at t_min: the correction alone would ask them to push
    low = robot.with_changes(t_ref=40.0)
    c = np.full(8, 40.0)
    assert (c + np.linalg.pinv(A) @ (b - A @ c)).min() < 0.0
    T = low.static_tensions(X)
    assert T.min() == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(A @ T, b, atol=1e-8)


def test_a_light_platform_rated_for_kilonewtons_holds_with_a_reference_near_its_weight():
    # CASPR's SEGESTA (0.125 kg, cables rated 0–5000 N): nearest to the default reference
    # (2.5 kN) the distribution commands up to 5 kN in motion and this robot-campaign case
    # diverges; with t_ref = 5 N it completes
    from cablerobot import campaign_robot as crb

    robot = cr.load_robot(DATA / "SEGESTA")
    assert robot.n_cables == 10 and robot.reference_tension().tolist() == [2500.0] * 10
    outcome = {}
    for ref in (None, 5.0):
        settings = crb.RobotCampaign(robot.with_changes(t_ref=ref))
        case = crb.draw_cases(5, settings, seed=1)[4]
        outcome[ref] = cr.simulate(crb.case_scenario(case, settings, "cbf"), warn=False)
    wide, near = outcome[None], outcome[5.0]
    assert wide.summary["status"] == "diverged" and wide.tensions_cmd.max() == 5000.0
    assert near.summary["status"] == "ok" and not near.summary["obstacles"]["collided"]
    assert near.summary["final_position_error_norm"] < 0.01 and near.tensions_cmd.max() < 10.0


def test_limits_that_make_the_goal_statically_infeasible(tmp_path):
    robot = cr.load_robot(_robot_file(tmp_path, "t_min = 0.0\nt_max = 50.0"))
    with pytest.raises(cr.WrenchInfeasibleError, match=r"start: statically infeasible: .*wrench"):
        cr.load_scenario("ipanema1-regulation").with_changes(robot=robot)


def test_six_cable_limits_are_checked_at_the_start():
    base = cr.load_robot("robocrane")
    robot = base.with_changes(t_min=5.0)  # the static tensions are about 3.8 N
    with pytest.raises(cr.WrenchInfeasibleError, match=r"outside its limits \[5, 1000\] N"):
        cr.load_scenario("robocrane-regulation").with_changes(robot=robot)


def test_a_six_cable_payload_beyond_the_tension_limit_is_a_static_violation():
    # RoboCrane's goal holds 202.5 kg before a cable reaches its 1000 N (static_goal_limit);
    # 250 kg used to raise a PoseError out of evaluate, and so out of a DLCC search past it
    from cablerobot.dlcc import evaluate, static_goal_limit

    sc = cr.load_scenario("robocrane-regulation")
    assert static_goal_limit(sc).payload < 250.0
    e = evaluate(sc, 250.0)
    assert not e.feasible and [v.constraint for v in e.violations] == ["static"]
    assert "goal: statically infeasible" in e.violations[0].detail
    assert "outside its limits [0, 1000] N" in e.violations[0].detail


def test_exact_distribution_needs_six_cables():
    with pytest.raises(cr.ConfigError, match="'exact' inverts S_J and needs 6 cables"):
        cr.load_scenario("cogiro-regulation").with_changes(tension_distribution="exact")


def test_robot_constructor_checks_limit_shapes():
    r = cr.load_robot("icasbot")
    with pytest.raises(cr.ConfigError, match=r"t_max: expected shape \(6,\)"):
        Robot(**{**{k: getattr(r, k) for k in r.__dataclass_fields__}, "t_max": [1.0, 2.0]})


# -- workspace -----------------------------------------------------------------------------


def test_tension_margin_of_a_six_cable_robot_is_the_static_tensions_distance():
    from cablerobot.workspace import tension_margin

    robot = cr.load_robot("robocrane")
    X = robot.home_pose + np.array([0.2, -0.1, 0.1, 0, 0, 0])
    T = robot.static_tensions(X)  # unique for six cables
    expected = np.min(np.minimum(T - robot.t_min, robot.t_max - T))
    assert tension_margin(robot, X) == pytest.approx(expected, rel=1e-9)


def test_tension_margin_sign_tells_feasibility():
    from scipy.optimize import linprog

    from cablerobot.workspace import grid_poses, wrench_feasible_workspace

    robot = cr.load_robot("ipanema1")
    poses = grid_poses(robot, np.linspace(-1.5, 1.5, 4), [0.0, 1.2], [0.2, 1.0, 1.8])
    wmap = wrench_feasible_workspace(robot, poses, payload=5.0, n_workers=1)
    for X, ok in zip(wmap.poses, wmap.feasible, strict=True):
        S = robot.jacobian(X)
        lp = linprog(
            np.zeros(8),
            A_eq=S.T,
            b_eq=-robot.gravity_force(5.0),
            bounds=list(zip(robot.t_min, robot.t_max, strict=True)),
            method="highs",
        )
        assert ok == (lp.status == 0)
    assert 0 < wmap.feasible.sum() < len(poses)


def test_workspace_command_writes_its_files(tmp_path):
    from cablerobot.cli import main

    out = tmp_path / "ws"
    argv = ["workspace", "ipanema1", "--grid", "3", "3", "2", "--workers", "1", "--out", str(out)]
    assert main(argv) == 0
    lines = (out / "workspace.csv").read_text().splitlines()
    assert lines[0] == "x,y,z,psi,theta,phi,feasible,margin" and len(lines) == 19
    for name in ("workspace.png", "workspace_3d.png"):
        assert (out / name).stat().st_size > 5000
    assert main(["workspace", "ipanema1", "--grid", "0", "3", "2", "--out", str(out)]) == 2


@pytest.mark.parametrize("law", ["guarded", "cbf"])
def test_avoidance_runs_on_an_eight_cable_robot(law):
    # the barrier filter once stopped here at 0.197 s, the first sample where a barrier row
    # broke: its give-way's tension problem failed the pivot test (see give_way_general_into)
    from cablerobot.obstacles import AvoidanceSettings, Obstacle

    sc = cr.load_scenario("ipanema1-regulation")
    mid = 0.5 * (sc.start[:3] + sc.goal[:3]) + np.array([0.0, 0.0, 0.01])
    settings = AvoidanceSettings(0.15, 1.0, cr.LQRSettings(10.0, 1.0, 1.0), margin=0.02, law=law)
    sc = sc.with_changes(obstacles=(Obstacle.static(mid, 0.02),), avoidance=settings)
    off = cr.simulate(sc, avoidance=False, warn=False).summary
    on = cr.simulate(sc, warn=False)
    assert off["obstacles"]["collided"]
    assert on.summary["status"] == "ok" and on.summary["completed"]
    assert not on.summary["obstacles"]["collided"]
    assert on.summary["obstacles"]["min_clearance"] > 0.015
    assert on.tensions.shape[1] == 8
    assert on.tensions.min() >= -1e-9 and on.tensions.max() <= 720 + 1e-9


def test_dlcc_of_a_redundant_robot_names_the_wrench_limit():
    from cablerobot.dlcc import dlcc

    sc = cr.load_scenario("ipanema1-regulation").with_changes(duration=3.0)
    res = dlcc(sc, resolution=0.5, max_payload=200.0, step=20.0, n_workers=1)
    assert 0 < res.dlcc < 200.0
    # measured: the wrench becomes infeasible within [0, 720] N at 22.8 kg (t = 2.79 s)
    assert res.binding.constraint == "wrench"
    # just above the DLCC some constraint fails; just below, every one holds
    assert res.lower.feasible and not res.upper.feasible
    assert res.upper.payload - res.lower.payload <= 0.5


def test_a_payload_the_limits_cannot_hold_at_rest_is_a_static_violation():
    from cablerobot.dlcc import evaluate

    e = evaluate(cr.load_scenario("ipanema1-regulation"), 100.0)
    assert not e.feasible and e.violations[0].constraint == "static"
    assert "statically infeasible" in e.violations[0].detail
