"""The simulated NAO: kinematics against the published lengths, limits, mass, perception,
reaching, walking, determinism of the training data."""
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from replication.core.config import ReplicationConfig
from replication.robot import body, command_outcomes, perception, reach, walk
from replication.robot import training_data as trials
from replication.robot.sim import World

pytestmark = pytest.mark.slow  # subprocess or simulator tests: outside the fast loop (pytest -m "not slow")

TOL = ReplicationConfig().protocol.success_tolerance_cm  # the default run's tolerance, passed explicitly


@pytest.fixture(scope="module")
def world():
    w = World(fixed_base=True)
    yield w
    w.close()


def test_forward_kinematics_matches_published_lengths(world):
    zero = {f"L{j}": 0.0 for j in body.ARM_JOINTS}
    world.p.resetJointState(world.robot, world.joint["LElbowRoll"][0], 0.0, physicsClientId=world.cid)
    for name in zero:
        world.p.resetJointState(world.robot, world.joint[name][0], 0.0, physicsClientId=world.cid)
    d = (world.link_position("LPalm") - world.shoulder_position("L")) * 1000
    assert d[0] == pytest.approx(218.7, abs=1.0)  # 105 + 55.95 + 57.75 mm
    assert d[1] == pytest.approx(15.0, abs=1.0) and d[2] == pytest.approx(-12.31, abs=1.0)
    sh = world.shoulder_position("L") - world.link_position("torso")
    assert sh[1] * 1000 == pytest.approx(98.0, abs=1.0) and sh[2] * 1000 == pytest.approx(100.0, abs=1.0)


def test_urdf_joint_limits_are_the_documented_ones():
    root = ET.fromstring(body.urdf_text())
    lim = {j.get("name"): j.find("limit") for j in root.iter("joint") if j.get("type") == "revolute"}
    for name, (lo, hi) in body.ARM_LIMITS_DEG.items():
        el = lim[f"L{name}"]
        assert math.degrees(float(el.get("lower"))) == pytest.approx(lo, abs=1e-3)
        assert math.degrees(float(el.get("upper"))) == pytest.approx(hi, abs=1e-3)
    r = lim["RShoulderRoll"]
    assert math.degrees(float(r.get("lower"))) == pytest.approx(-76.0, abs=1e-3)
    assert len(lim) == 2 + 2 * 5 + 2 * 6  # head, arms, legs: NAO's 24 revolute joints (+ hands)


def test_total_mass_is_naos():
    with World(fixed_base=False) as w:
        assert 5.2 <= w.total_mass() <= 5.3
    assert body.total_mass() == pytest.approx(5.2006, abs=1e-3)


def test_setting_a_joint_outside_its_limits_is_an_error(world):
    with pytest.raises(ValueError, match="outside its limits"):
        world.set_joints({"LElbowRoll": 0.5})


@pytest.mark.parametrize("d_cm", [13, 21, 40, 100, 142])
def test_familiar_size_depth_is_close(world, d_cm):
    world.set_joints({**body.rest_arm_angles("L"), **body.rest_arm_angles("R")})
    world.place_ball(d_cm / 100)
    est = perception.estimate_depth(world)
    assert est.estimate_cm == pytest.approx(d_cm, rel=0.06)


@pytest.mark.parametrize("d_cm,ok", [(13, True), (15, True), (21, True), (23, False), (26, False)])
def test_reaching_succeeds_only_within_the_arm(world, d_cm, ok):
    world.set_joints({**body.rest_arm_angles("L"), **body.rest_arm_angles("R")})
    b = world.place_ball(d_cm / 100)
    r = reach.reach(world, b.position, success_tolerance_cm=TOL)
    assert r.success is ok
    assert reach.reach(world, b.position).success is None  # no tolerance given: not judged
    if not ok:  # physical: the palm stops at the arm's length, short of the ball
        assert r.horizontal_reach_cm < 22.5 and r.hand_error_cm > 1.0
    assert not r.self_contact


def test_walking_moves_the_robot_about_a_step_per_step():
    with World(fixed_base=False) as w:
        walk.settle_standing(w)
        r = walk.walk(w, 2, 0.04)
    assert not r.fell
    assert 3.0 < r.achieved_step_cm < 4.5
    assert abs(r.drift_cm) < 1.0 and abs(r.heading_change_deg) < 5


def test_walk_rejects_a_negative_step_count():
    with World(fixed_base=False) as w, pytest.raises(ValueError, match="n_steps"):
        walk.walk(w, -1)


def test_robot_trials_are_identical_for_the_same_seed():
    cfg = trials.RobotDataConfig(n_trials=8, border_probe_cm=(21.0, 23.0), walk_probe_steps=1)
    a = trials.collect(cfg, np.random.default_rng(5))
    b = trials.collect(cfg, np.random.default_rng(5))
    assert a == b
    c = trials.collect(cfg, np.random.default_rng(6))
    assert c["trials"]["true_cm"] != a["trials"]["true_cm"]


def test_robot_trials_are_cached_by_content_hash(cache_dir):
    cfg = trials.RobotDataConfig(n_trials=8, border_probe_cm=(21.0,), walk_probe_steps=1)
    a = trials.load_or_collect(cfg, 1, cache_dir, success_tolerance_cm=TOL)
    files = list(cache_dir.rglob("*.json"))
    assert len(files) == 1
    assert trials.load_or_collect(cfg, 1, cache_dir, success_tolerance_cm=TOL) == a
    trials.load_or_collect(cfg, 2, cache_dir, success_tolerance_cm=TOL)
    assert len(list(cache_dir.rglob("*.json"))) == 2
    assert "reach_border_cm" in a


def test_cached_robot_data_store_errors_and_success_follows_the_tolerance(cache_dir):
    """The cache holds errors only; success is derived after loading at the run's tolerance, so a
    tolerance variant never reads another tolerance's successes."""
    import json

    cfg = trials.RobotDataConfig(n_trials=8, border_probe_cm=(21.0, 26.0), walk_probe_steps=1)
    a = trials.load_or_collect(cfg, 1, cache_dir, success_tolerance_cm=TOL)
    (entry,) = cache_dir.rglob("*.json")
    assert "success" not in entry.read_text() and "largest_successful" not in entry.read_text()
    err = [e for e in a["trials"]["hand_error_cm"] if e is not None]
    tight = min(err) / 2  # below every error: nothing succeeds
    b = trials.load_or_collect(cfg, 1, cache_dir, success_tolerance_cm=tight)
    assert len(list(cache_dir.rglob("*.json"))) == 1  # the same cache entry
    assert any(a["trials"]["success"]) and not any(b["trials"]["success"])
    assert a["success_tolerance_cm"] == TOL and b["success_tolerance_cm"] == tight
    assert [p["success"] for p in a["border_probes"]] == [p["hand_error_cm"] < TOL for p in a["border_probes"]]
    assert b["largest_successful_probe_cm"] is None
    assert json.loads(entry.read_text())["value"]["trials"]["hand_error_cm"] == a["trials"]["hand_error_cm"]
    with pytest.raises(ValueError, match="tolerance"):
        trials.with_success(a, 0.0)


def test_training_body_predicts_what_pybullet_executes_past_the_border(cache_dir):
    """One body: a reach command 10 cm past the arm's border, after 0 and 1 steps, gives the same
    palm in the training body (built from the measured table) and in a fresh simulation."""
    from replication.robot.sim import DEFAULT_BALL_BELOW_CM

    targets = (20.0, 32.0)
    table = trials.walk_then_reach(4.0, 1, targets, cache_dir, lateral_jitter_cm=0.0, ball_below_cm=DEFAULT_BALL_BELOW_CM)
    assert table["lateral_cm"] == [0.0]
    data = trials.load_or_collect(trials.RobotDataConfig(n_trials=8, border_probe_cm=(21.0,),
                                                         walk_probe_steps=1), 3, cache_dir,
                                  success_tolerance_cm=TOL)
    bodym = trials.measured_body(data, table, 1.0)
    for n in (0, 1):
        with World(fixed_base=False) as w:
            walk.settle_standing(w)
            sh0 = w.shoulder_position("L")
            walk.walk(w, n, 0.04)
            r = reach.reach(w, command_outcomes.reach_target(w, 32.0, 0.0, sh0))
            fresh = 100 * (r.palm - sh0)
        for ball in (21.0, 25.0):
            e_fresh = command_outcomes.hand_error_cm(fresh, ball, DEFAULT_BALL_BELOW_CM)
            e_body = bodym.reach_error(32.0, ball, None, n)
            assert abs(e_fresh - e_body) < 0.3
    assert bodym.walk(1) == pytest.approx(table["advance_cm"][1])
    with pytest.raises(ValueError, match="not measured"):
        bodym.reach_error(40.0, 21.0, None, 0)
    with pytest.raises(ValueError, match="whole steps"):
        bodym.walk(2)


def test_walk_then_reach_table_does_not_depend_on_the_process_split():
    a = command_outcomes.measure_walk_then_reach(1, 4.0, (20.0, 30.0), (-1.0, 1.0), workers=1)
    b = command_outcomes.measure_walk_then_reach(1, 4.0, (20.0, 30.0), (-1.0, 1.0), workers=2)
    assert a == b and np.shape(a["palm_rel_initial_shoulder_cm"]) == (2, 2, 2, 3)
    assert a["lateral_cm"] == [-1.0, 1.0]
    # the palm follows the ball's offset: within reach it lands about 2 cm apart sideways
    p = np.array(a["palm_rel_initial_shoulder_cm"])
    assert p[0, 0, 1, 1] - p[0, 0, 0, 1] == pytest.approx(2.0, abs=0.2)
    # executing the same commands one by one gives the table's palms
    ex = command_outcomes.execute_commands(4.0, [(1, 30.0, 1.0), (0, 20.0, -1.0)], workers=1)
    assert ex["palm_rel_initial_shoulder_cm"] == [p[1, 1, 1].tolist(), p[0, 0, 0].tolist()]
    # a row measured on its own is the table's row; the standing row takes no step, so it is the
    # same at another step length (tables of the step-length sweep share it)
    (standing,) = command_outcomes.measure_walk_then_reach_rows([0], 3.0, (20.0, 30.0), (-1.0, 1.0), workers=1)
    assert standing == {"n_steps": 0, "advance_cm": a["advance_cm"][0], "drift_cm": a["drift_cm"][0],
                        "fell": a["fell"][0], "palms": a["palm_rel_initial_shoulder_cm"][0]}


def test_executed_commands_do_not_depend_on_the_process_split():
    cmds = [(1, 30.0, 1.0), (0, 20.0, -1.0), (0, 22.5, 0.0), (1, 21.0, -1.0), (0, 14.84, 1.0)]
    a = command_outcomes.execute_commands(4.0, cmds, workers=1)
    assert command_outcomes.execute_commands(4.0, cmds, workers=2) == a


def test_robot_trials_and_presentations_do_not_depend_on_the_process_split():
    """The fixed-base trials (camera estimate, kinematic reach) split over processes, each part in
    its own fresh world, give the bytes of one world doing them all (``workers=1``)."""
    import json

    cfg = trials.RobotDataConfig(n_trials=8, border_probe_cm=(21.0, 24.0))
    one = trials.collect(cfg, np.random.default_rng(5), workers=1)
    split = trials.collect(cfg, np.random.default_rng(5), workers=2)
    assert json.dumps(split) == json.dumps(one)
    d, lat = [14.84, 22.84, 27.84], [[-1.0, 0.0, 1.0]] * 3
    assert trials.measure_presentations(d, lat, workers=2) == trials.measure_presentations(d, lat, workers=1)


def test_cylinder_inertia_along_its_real_axis_matches_the_rotated_tensor():
    m, r, L = 0.158, 0.02, 0.105
    z = np.diag(body._inertia_cyl(m, r, L, "z"))
    rot = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], float)  # the capsule's z turned onto x
    assert np.allclose(np.diag(body._inertia_cyl(m, r, L, "x")), rot @ z @ rot.T)
    xml = ET.fromstring(body.urdf_text())
    bicep = next(l for l in xml.iter("link") if l.get("name") == "LBicep").find("inertial/inertia")
    assert float(bicep.get("ixx")) == pytest.approx(m * r**2 / 2, rel=1e-3)


def test_total_mass_on_a_fixed_base_is_the_whole_robot():
    with World(fixed_base=True) as w:
        assert w.total_mass() == pytest.approx(body.total_mass(), abs=1e-3)


def test_fixed_base_world_stands_with_its_soles_on_the_floor():
    with World(fixed_base=True) as w:
        for side in ("L", "R"):
            lo, _ = w.p.getAABB(w.robot, w.link[f"{side}Foot"], physicsClientId=w.cid)
            assert abs(lo[2]) < 0.003, f"{side} sole at {lo[2] * 100:.2f} cm"
        w.step(240)  # the legs hold the stance: no crouch after a second
        from replication.robot.stance import stance_angles

        want = stance_angles()
        q = w.joint_angles(["LKneePitch", "RKneePitch", "LHipPitch"])
        assert np.allclose(q, [want["LKneePitch"], want["RKneePitch"], want["LHipPitch"]], atol=0.05)


def test_a_hand_driven_into_the_chest_is_reported():
    import math

    with World(fixed_base=True) as w:
        # Within the joint limits, an arm folded inwards drives the hand into the chest.
        w.set_joints({"LShoulderPitch": math.radians(60), "LShoulderRoll": math.radians(-18),
                      "LElbowYaw": math.radians(45), "LElbowRoll": math.radians(-88)})
        assert w.arm_touches_torso("L")
        w.set_joints({**body.rest_arm_angles("L")})
        assert not w.arm_touches_torso("L")


def test_urdf_actuators_and_centres_of_mass_are_the_published_ones():
    xml = ET.fromstring(body.urdf_text())
    for j in xml.iter("joint"):
        if j.get("type") != "revolute":
            continue
        lim = j.find("limit")
        effort, velocity = body.actuator(j.get("name"))
        assert float(lim.get("effort")) == effort and float(lim.get("velocity")) == velocity
    links = {link.get("name"): link for link in xml.iter("link")}
    for ours, kind in (("torso", "torso"), ("LBicep", "biceps"), ("RBicep", "biceps"), ("LHand", "hand"),
                       ("RThigh", "thigh"), ("LFoot", "foot")):
        com = [float(x) for x in links[ours].find("inertial/origin").get("xyz").split()]
        want = list(body.COM[kind])
        if ours.startswith("R"):
            want[1] = -want[1]
        assert com == pytest.approx(want, abs=1e-9), ours


def test_no_reach_or_walk_exceeds_naos_actuator_limits():
    from replication.robot.sim import LoadMonitor

    with World(fixed_base=True) as w:
        w.load_monitor = LoadMonitor()
        w.place_ball(0.26)  # past the border: the arm is driven to full stretch
        reach.reach(w, w.ball.position, dynamics=True)
        w.place_ball(0.14)
        reach.reach(w, w.ball.position, dynamics=True)
        assert w.load_monitor.torque["LShoulderPitch"] > 0.1  # it did measure something
        assert w.load_monitor.excess(w) == []
    with World(fixed_base=False) as w:
        walk.settle_standing(w)
        w.load_monitor = LoadMonitor()
        r = walk.walk(w, 1)
        assert not r.fell
        assert w.load_monitor.excess(w) == []


def test_a_load_monitor_reports_a_joint_past_its_limit():
    from replication.robot.sim import LoadMonitor

    with World(fixed_base=True) as w:
        m = LoadMonitor()
        m.torque["LShoulderPitch"] = 2.0
        assert m.excess(w) == ["LShoulderPitch: torque 2.000 > 1.329 N m"]


@pytest.mark.parametrize("lateral_cm", [-1.0, 0.0, 1.0])
def test_kinematic_reach_matches_the_dynamic_reach_on_a_grid(lateral_cm):
    from replication.robot import margins

    rows = margins.with_same_success(margins.compare_reach_paths(lateral_cm=(lateral_cm,)), TOL)
    assert [r["distance_cm"] for r in rows] == [13.0, 17.0, 21.0, 22.5, 23.0, 26.0, 34.0]
    for r in rows:
        d = r["distance_cm"]
        assert r["palm_difference_cm"] < 0.05, d
        assert r["same_success"] and r["same_contact"]


def test_reach_margins_bracket_the_border_and_grow_with_the_ball_height():
    from replication.robot import margins

    rows = margins.reach_margins(below_cm=(0.0, 3.0, 6.0), tolerance_cm=TOL)
    for r in rows:
        assert 21.0 < r["success_border_cm"] < 23.5
    borders = [r["success_border_cm"] for r in rows]
    assert borders == sorted(borders, reverse=True)  # a lower ball is harder to reach
    with World(fixed_base=True) as w:
        b = margins.success_border_cm(w, TOL)
        assert margins.kinematic_hand_error_cm(w, b) < TOL <= margins.kinematic_hand_error_cm(w, b + 0.02)
        with pytest.raises(ValueError, match="lo_cm"):
            margins.success_border_cm(w, TOL, lo_cm=25.0, hi_cm=30.0)
        with pytest.raises(ValueError, match="hi_cm"):
            margins.success_border_cm(w, TOL, lo_cm=15.0, hi_cm=20.0)


def test_the_estimate_needs_a_full_size_image(world):
    world.place_ball(0.3)
    with pytest.raises(ValueError, match="servo_iterations"):
        perception.estimate_depth(world, servo_iterations=0)
