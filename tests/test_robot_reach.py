"""The reach takes the best pose (checked against an independent dense search), the arm's own
kinematics equal PyBullet's, the body is solid (arm-chest, hand-head), and the actuator caps bind
where the chapter says (a check that fails if a cap is removed or raised)."""
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from replication.core.config import ReplicationConfig
from replication.robot import arm, body, reach
from replication.robot.sim import DEFAULT_BALL_BELOW_CM, World

TOL = ReplicationConfig().protocol.success_tolerance_cm

#: The acceptance grid: 13 distances (in reach, at the border, beyond) x 3 ball heights (level with
#: the shoulder, Experiment 1's, lower).
GRID_DISTANCES_CM = (13.0, 15.0, 17.0, 19.0, 20.0, 21.0, 21.5, 22.0, 22.5, 23.0, 24.0, 26.0, 30.0)
GRID_BELOW_CM = (0.0, DEFAULT_BALL_BELOW_CM, 6.0)


# --- an independent search: generic URDF chain kinematics, dense grid, compass refinement ------
def _chain(side="L"):
    """The joints from the torso to the palm as the generated URDF states them (parsed as XML):
    (origin xyz, origin rpy, axis or None, lower, upper) per joint, root first."""
    root = ET.fromstring(body.urdf_text())
    by_child = {j.find("child").get("link"): j for j in root.iter("joint")}
    link, chain = f"{side}Palm", []
    while link in by_child:
        j = by_child[link]
        o = j.find("origin")
        ax = j.find("axis")
        lim = j.find("limit")
        chain.append((np.array([float(v) for v in o.get("xyz").split()]),
                      np.array([float(v) for v in o.get("rpy").split()]),
                      None if ax is None else np.array([float(v) for v in ax.get("xyz").split()]),
                      None if lim is None else float(lim.get("lower")),
                      None if lim is None else float(lim.get("upper"))))
        link = j.find("parent").get("link")
    return chain[::-1]


def _rodrigues(axis, q):
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(q)[:, None, None] * k + (1 - np.cos(q))[:, None, None] * (k @ k)


def _rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], [-sp, cp * sr, cp * cr]])


def _generic_palm(chain, q):
    """Palm (N, 3) in the torso frame for joint values q (N, 5), composing the chain's transforms."""
    n = len(q)
    pos, rot = np.zeros((n, 3)), np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    k = 0
    for xyz, rpy, axis, _lo, _hi in chain:
        pos = pos + rot @ xyz
        rot = rot @ _rpy(*rpy)
        if axis is not None:
            rot = rot @ _rodrigues(axis, q[:, k])
            k += 1
    return pos


@pytest.fixture(scope="module")
def dense():
    chain = _chain("L")
    lims = [(lo, hi) for _x, _r, ax, lo, hi in chain if ax is not None]
    axes = [np.linspace(lo, hi, n) for (lo, hi), n in zip(lims, (19, 11, 19, 11, 9))]
    q = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 5)
    palms = np.concatenate([_generic_palm(chain, c) for c in np.array_split(q, 40)])
    return chain, np.array(lims), q, palms


def _dense_best(dense, target, seeds=6):
    """The best palm error (m) over the dense grid, its ``seeds`` nearest poses each refined by a
    compass search (all at once; halving steps from a tenth of each joint's range down to 1e-6 rad)
    within the limits."""
    chain, lims, q_grid, palms = dense
    d = np.linalg.norm(palms - target, axis=1)
    idx = np.argsort(d)[:seeds]
    q, e = q_grid[idx].copy(), d[idx]
    step = np.tile((lims[:, 1] - lims[:, 0]) / 10, (seeds, 1))
    moves = np.vstack([np.eye(5), -np.eye(5)])
    while step.max() > 1e-6:
        trial = np.clip(q[:, None, :] + moves[None] * step[:, None, :], lims[:, 0], lims[:, 1])
        te = np.linalg.norm(_generic_palm(chain, trial.reshape(-1, 5)) - target, axis=1).reshape(seeds, 10)
        j = np.argmin(te, axis=1)
        better = te[np.arange(seeds), j] < e - 1e-13
        q = np.where(better[:, None], trial[np.arange(seeds), j], q)
        e = np.where(better, te[np.arange(seeds), j], e)
        step = np.where(better[:, None], step, step / 2)
    k = int(np.argmin(e))
    return q[k], e[k]


def _replay_error_cm(w, q, target):
    for name, qi in zip(body.ARM_JOINTS, q):
        w.p.resetJointState(w.robot, w.joint[f"L{name}"][0], float(qi), physicsClientId=w.cid)
    return 100 * float(np.linalg.norm(w.link_position("LPalm") - target))


@pytest.mark.slow
def test_the_reach_is_within_0_05_cm_of_an_independent_dense_search(dense):
    rows = []
    with World(fixed_base=True) as w:
        torso = w.link_position("torso")
        for below in GRID_BELOW_CM:
            w.ball_below_m = below / 100
            for d in GRID_DISTANCES_CM:
                w.set_joints({**body.rest_arm_angles("L")})
                target = w.ball_point(d)
                ours = reach.reach(w, target, dynamics=False).hand_error_cm
                q, _e = _dense_best(dense, target - torso)
                theirs = _replay_error_cm(w, q, target)  # the independent pose, in PyBullet
                rows.append((below, d, ours, theirs))
    for row in rows:
        print("below %.1f cm, ball %.1f cm: reach %.4f cm, dense %.4f cm" % row)
    assert len(rows) >= 30
    worse = [(b, d, round(o, 4), round(t, 4)) for b, d, o, t in rows if o > t + 0.05]
    assert not worse, worse
    # the two searches see the same arm: neither finds much better than the other
    assert max(abs(o - t) for _b, _d, o, t in rows) < 0.05
    # and the grid spans successes and failures at every height
    for below in GRID_BELOW_CM:
        ok = [o < TOL for b, _d, o, _t in rows if b == below]
        assert any(ok) and not all(ok)


def test_arm_kinematics_equal_pybullets_at_random_poses():
    rng = np.random.default_rng(7)
    with World(fixed_base=False) as w:
        for side in ("L", "R"):
            lo, hi = arm.limits_rad(side)
            names = [f"{side}{j}" for j in body.ARM_JOINTS]
            assert np.allclose(lo, [w.joint[n][1] for n in names], atol=1e-12)
            assert np.allclose(hi, [w.joint[n][2] for n in names], atol=1e-12)
            q = lo + (hi - lo) * rng.random((20, 5))
            ours = arm.palm_in_torso(q, side)
            for qi, pi in zip(q, ours):
                for n, a in zip(names, qi):
                    w.p.resetJointState(w.robot, w.joint[n][0], float(a), physicsClientId=w.cid)
                origin, rot = reach.torso_pose(w)
                assert np.allclose(origin + rot @ pi, w.link_position(f"{side}Palm"), atol=1e-6)
            # the Jacobian is the derivative of the palm
            p0, jac = arm.arm_frames(q[:3], side)
            for k in range(5):
                dq = np.zeros(5)
                dq[k] = 1e-7
                num = (arm.palm_in_torso(q[:3] + dq, side) - p0) / 1e-7
                assert np.allclose(num, jac[:, :, k], atol=1e-5)


def test_the_best_pose_beats_the_natural_start_at_the_border():
    """Level with the shoulder, the arm's best pose reaches a 13 cm ball within 0.77 cm, which the
    damped least squares from the natural start missed by 1.03 cm (issue 25)."""
    with World(fixed_base=True) as w:
        w.ball_below_m = 0.0
        target = w.ball_point(13.0)
        r = reach.reach(w, target, dynamics=False, success_tolerance_cm=TOL)
    assert r.success and r.hand_error_cm < 0.8


def test_a_hand_driven_into_the_chest_stays_outside():
    """The chest is solid: commanded into it, the hand stops at its surface (it would end 58 mm
    inside if the torso only detected contact); and a reach for a point inside the chest refuses
    every pose that enters the body."""
    into_chest = {"LShoulderPitch": math.radians(60), "LShoulderRoll": math.radians(-18),
                  "LElbowYaw": math.radians(45), "LElbowRoll": math.radians(-88)}
    with World(fixed_base=True) as w:
        w.set_joints(into_chest)  # posed there directly (no dynamics): the hand is inside
        assert w.arm_touches_torso("L") and w.arm_penetration_m("L") > 0.03
        w.set_joints({**body.rest_arm_angles("L")})
        assert w.arm_penetration_m("L") == 0.0
        w.step(120)
        w.set_joints(into_chest, reset=False)  # driven there by the motors
        w.step(480)
        assert w.arm_penetration_m("L") < 0.002
        q = w.joint_angles(list(into_chest))
        assert abs(q[0] - into_chest["LShoulderPitch"]) + abs(q[2] - into_chest["LElbowYaw"]) > 0.1
        # a target inside the chest: the reach ends outside it
        w.set_joints({**body.rest_arm_angles("L")})
        inside = w.link_position("torso") + np.array([0.02, 0.03, 0.05])
        r = reach.reach(w, inside, dynamics=False)
        assert w.arm_penetration_m("L") == 0.0 and r.hand_error_cm > 1.0


def test_a_hand_driven_into_the_head_stays_outside():
    into_head = {"LShoulderPitch": math.radians(-100), "LShoulderRoll": math.radians(-6),
                 "LElbowYaw": 0.0, "LElbowRoll": math.radians(-88.5), "LWristYaw": math.radians(-70)}
    with World(fixed_base=True) as w:
        w.set_joints(into_head)
        assert w.arm_penetration_m("L") > 0.03
        w.set_joints({**body.rest_arm_angles("L")})
        w.step(120)
        w.set_joints(into_head, reset=False)
        w.step(480)
        assert w.arm_penetration_m("L") < 0.002


def test_the_crosscheck_sees_every_mass_carrying_link_and_random_poses():
    from replication.robot import crosscheck

    ref = crosscheck.load_reference()  # the vendored numbers of qibullet 1.4.6's nao.urdf
    res = crosscheck.crosscheck(ref)
    s = res["summary"]
    heavy = {n for n, link in ref["links"].items() if link["mass"] > crosscheck.MASS_CARRYING_KG}
    assert {r["ref"] for r in res["links"]} == heavy and not s["unmatched"]
    assert {r["ours"] for r in res["links"]} >= {"LHand", "LFoot", "LAnkle"}  # matched by role, not name
    assert s["fk_poses"] == crosscheck.RANDOM_POSES + 1
    # one frame differs: qibullet's right palm offset is 12.13 mm below the wrist axis, the left
    # one and Aldebaran's published HandOffsetZ 12.31 mm (the model keeps the published value)
    assert {r["role"] for r in res["fk"] if r["max_mm"] > 1e-6} == {"RHand"}
    assert s["worst_com_mm"] < 1e-6
    assert all(len(r["inertia_diag_ratio"]) == 3 for r in res["links"])
    assert s["inertia_ratio_min"] < 0.5 < 1.5 < s["inertia_ratio_max"]  # primitive shapes, not the CAD's


def test_a_moved_joint_shows_in_the_crosscheck(monkeypatch):
    from replication.robot import crosscheck

    monkeypatch.setattr(body, "UPPER_ARM_LENGTH", body.UPPER_ARM_LENGTH + 0.001)
    res = crosscheck.crosscheck(crosscheck.load_reference())
    assert res["summary"]["worst_fk_mm"] > 0.9 and res["summary"]["worst_origin_mm"] > 0.9


def test_the_torque_caps_are_naos_and_bind_during_a_reach():
    """Fails if a cap is removed or raised: in the table (against SoftBank's model, vendored) or in
    the motors (the applied torque is measured, not the setting)."""
    from replication.robot import actuators, crosscheck

    ref = crosscheck.load_reference()
    with World(fixed_base=True) as w:
        for name, (effort, _velocity) in w.actuator.items():
            assert effort == pytest.approx(ref["joints"][name]["effort"], rel=1e-3), name
    cap = ref["joints"]["LShoulderPitch"]["effort"]
    real = actuators.reach_under_caps(17.0)
    assert real["max_torque_nm"]["LShoulderPitch"] <= cap * (1 + 1e-6)
    assert real["seconds_at_cap"]["LShoulderPitch"] > 0  # it binds
    raised = actuators.reach_under_caps(17.0, effort_scale=actuators.RAISED_CAPS)
    assert raised["max_torque_nm"]["LShoulderPitch"] > 2 * cap  # what the check sees on a raised cap
    assert raised["seconds_at_cap"]["LShoulderPitch"] == 0
    assert raised["settling_s"] < real["settling_s"]  # the caps slow the reach
    assert abs(raised["hand_error_cm"] - real["hand_error_cm"]) < 0.05  # and cost no accuracy here


def test_the_gaze_check_reports_a_head_at_its_pitch_limit():
    from replication.robot import perception

    near, far = perception.gaze_check((17.0, 40.0))
    assert near["pitch_at_limit"] and near["head_pitch_deg"] == pytest.approx(body.HEAD_LIMITS_DEG["HeadPitch"][1])
    assert near["off_centre_px"] > 5  # the ball is not centred there
    assert not far["pitch_at_limit"] and far["off_centre_px"] < 2
    assert abs(near["estimate_error_percent"]) < 1 and abs(far["estimate_error_percent"]) < 1
