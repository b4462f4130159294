"""How soon does the arm settle, and how far does the palm still move after?  The measurement behind
the reach's settle criterion (``body.settle_*``): every reach command of the default walk-then-reach
table (0-3 steps x the 62 reach targets x the lateral grid) and the test presentations' reaches for
the ball (0 steps, each test distance, each grid offset), each executed for the full 1.5 s with the
reaching arm's joint speeds and the palm recorded after every simulation step.

For each candidate criterion (joint-speed threshold, palm-speed threshold, hold time) it prints the
distribution of the settle times and the palm's largest distance from its 1.5 s position, and how
many (command, ball) pairs at the test distances would change success at the 1 cm tolerance.  A
recorded reach is the unrecorded one to the bit (checked on the first commands of every job), so cutting a
trace at its settle time is what a reach stopping there measures.

What it found (this machine kind, PyBullet 3.2.7, 759 reaches): the arm's commanded motion ends by
1.14 s, but the free robot's palm never comes to rest within 1.5 s -- at 1.5 s it still moves at
0.057 cm/s (median; up to 0.42 cm/s), 0.0075 cm (median; up to 0.041 cm) over the last 0.25 s.
Even an oracle stopping each reach as early as its palm then stays within 5e-4 cm (the run-to-run
scale of ``check_libm_dependence.py``) of its 1.5 s point saves 0.6 % of the steps; criteria that
save ~15 % move the palm by up to 0.12 cm.  So no settle criterion meets that bound and saves time.

Not a test.  Usage: .venv/bin/python benchmarks/check_settle_criterion.py [--workers 2] [--save F.npz]
"""
import argparse
import itertools
import time
from pathlib import Path

import numpy as np

from replication.robot import body, command_outcomes as co, walk as walk_mod
from replication.robot.reach import REACH_SECONDS
from replication.robot.sim import TIME_STEP, World

TARGETS = [13.0 + k for k in range(62)]  # the reach actions (cm)
GRID = co.lateral_grid(1.0)
#: The default run's test distances (border anchor on this body, 22.84 cm border).
TEST_CM = [14.84, 16.84, 22.84, 24.84, 27.84]
TOL_CM = 1.0
#: Commands per job also executed unrecorded, to check that recording changes no bit.
CHECKED = 3


class Recorder:
    """Records, after each simulation step, the reaching arm's joint speeds (rad/s) and the palm (m)."""

    def __init__(self, side="L"):
        self.side = side
        self.speed, self.palm = [], []

    def record(self, w):
        idx = [w.joint[f"{self.side}{j}"][0] for j in body.ARM_JOINTS]
        self.speed.append([abs(w.p.getJointState(w.robot, j, physicsClientId=w.cid)[1]) for j in idx])
        self.palm.append(w.link_position(f"{self.side}Palm"))


def job(n, commands, step_cm=4.0):
    from replication.robot.reach import reach

    with World(fixed_base=False) as w:
        walk_mod.settle_standing(w)
        sh0 = w.shoulder_position("L")
        walk_mod.walk(w, n, step_cm / 100)
        walked = w.snapshot()
        out = []
        for t, y in commands:
            co._restore(w, walked)
            target = co.reach_target(w, t, y, sh0)
            rec = Recorder()
            pre = w.link_position("LPalm")
            w.load_monitor = rec
            r = reach(w, target)
            w.load_monitor = None
            palm = np.array(rec.palm)
            assert np.array_equal(palm[-1], r.palm)
            out.append({"n": n, "t": t, "y": y, "speed": np.array(rec.speed), "palm_m": palm, "pre_m": pre,
                        "shoulder0": sh0})
        # the first commands again without a recorder (the table's job): the recorded reach is the same bits
        plain = co._walk_then_reach_job(n, step_cm, commands[:CHECKED])
        for o, p in zip(out, plain["palms"]):
            assert (100 * (o["palm_m"][-1] - o["shoulder0"])).tolist() == p, "recording changed the reach"
    return out


def settle_index(speed, palm_m, pre_m, omega, v, hold_s):
    """First step index k (0-based, after step k+1) at which the last ``hold`` steps all had every
    joint speed < omega and palm speed < v; the last index if never."""
    prev = np.vstack([pre_m[None], palm_m[:-1]])
    vp = np.linalg.norm(palm_m - prev, axis=1) / TIME_STEP
    ok = (speed.max(axis=1) < omega) & (vp < v)
    hold = max(1, int(round(hold_s / TIME_STEP)))
    run = 0
    for k, c in enumerate(ok):
        run = run + 1 if c else 0
        if run >= hold:
            return k
    return len(ok) - 1


def errors(palm_cm, d, y):
    return np.linalg.norm(palm_cm - np.array([d, y, -100 * 0.03]), axis=-1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--save", default=None)
    ap.add_argument("--load", default=None)
    a = ap.parse_args()
    if a.load:
        z = np.load(a.load, allow_pickle=True)
        recs = list(z["recs"])
    else:
        jobs = []
        table_cmds = [(t, y) for t in TARGETS for y in GRID]
        for n in range(4):
            for part in co._halves(table_cmds):
                jobs.append((n, part))
        jobs.append((0, [(d, y) for d in TEST_CM for y in GRID]))  # the presentations' reach for the ball
        t0 = time.perf_counter()
        if a.workers > 1:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            with ProcessPoolExecutor(a.workers, mp_context=mp.get_context("fork")) as ex:
                parts = list(ex.map(job, *zip(*jobs)))
        else:
            parts = [job(n, c) for n, c in jobs]
        print(f"measured {sum(map(len, parts))} reaches in {time.perf_counter() - t0:.0f} s")
        recs = [r for p in parts for r in p]
        for i, r in enumerate(recs):
            r["kind"] = "presentation" if i >= 4 * len(table_cmds) else "table"
        if a.save:
            np.savez_compressed(a.save, recs=np.array(recs, dtype=object))
    n_steps = len(recs[0]["speed"])
    print(f"{len(recs)} reaches, {n_steps} steps each ({REACH_SECONDS} s at {1 / TIME_STEP:.0f} Hz)")
    q = (0.1, 0.5, 0.9, 1.0)
    end = [(np.nonzero(r["speed"].max(axis=1) >= 0.1)[0][-1] + 2) * TIME_STEP for r in recs]
    print("end of the commanded motion (every arm joint < 0.1 rad/s from then on), s: p10 %.3f p50 %.3f "
          "p90 %.3f max %.3f" % tuple(np.quantile(end, q)))
    v_end = [100 * np.linalg.norm(r["palm_m"][-1] - r["palm_m"][-2]) / TIME_STEP for r in recs]
    w_end = [r["speed"][-1].max() for r in recs]
    moved = [100 * np.linalg.norm(r["palm_m"][-1] - r["palm_m"][-1 - int(round(0.25 / TIME_STEP))]) for r in recs]
    print("palm speed at 1.5 s, cm/s: p10 %.3g p50 %.3g p90 %.3g max %.3g" % tuple(np.quantile(v_end, q)))
    print("largest arm-joint speed at 1.5 s, rad/s: p10 %.3g p50 %.3g p90 %.3g max %.3g" % tuple(np.quantile(w_end, q)))
    print("palm displacement from 1.25 to 1.5 s, cm: p10 %.3g p50 %.3g p90 %.3g max %.3g" % tuple(np.quantile(moved, q)))
    # The best any criterion could do: stop each reach at the first time after which its palm stays
    # within ``lim`` of its 1.5 s point (an oracle that knows the rest of the trace).
    for lim in (5e-4, 1e-3, 5e-3, 1e-2):
        t_or = []
        for r in recs:
            bad = np.nonzero(100 * np.linalg.norm(r["palm_m"] - r["palm_m"][-1], axis=1) >= lim)[0]
            t_or.append(min((bad[-1] + 2) * TIME_STEP, REACH_SECONDS) if bad.size else TIME_STEP)
        print(f"oracle stop, palm within {lim:g} cm of its 1.5 s point from then on, s: p10 %.3f p50 %.3f "
              f"p90 %.3f max %.3f; steps saved %.1f %%" % (*np.quantile(t_or, q), 100 * (1 - np.mean(t_or) / REACH_SECONDS)))
    print("omega rad/s  palm cm/s  hold s | settle s: min   p50   p90   max | max |palm-palm(1.5 s)| cm "
          "| (command, ball) pairs flipped | reaches capped")
    for omega, v_cm, hold in itertools.product((3e-2, 1e-2, 3e-3, 1e-3), (1.0, 0.3, 0.1, 0.03, 0.01),
                                               (0.05, 0.1, 0.2)):
        ts, diffs, flips, capped = [], [], 0, 0
        for r in recs:
            k = settle_index(r["speed"], r["palm_m"], r["pre_m"], omega, v_cm / 100, hold)
            capped += k == n_steps - 1
            ts.append((k + 1) * TIME_STEP)
            pa = 100 * (r["palm_m"][k] - r["shoulder0"])
            pb = 100 * (r["palm_m"][-1] - r["shoulder0"])
            diffs.append(np.linalg.norm(pa - pb))
            for d in TEST_CM:
                flips += bool(errors(pa, d, r["y"]) < TOL_CM) != bool(errors(pb, d, r["y"]) < TOL_CM)
        ts = np.array(ts)
        print(f"{omega:11.0e} {v_cm:10.2f} {hold:7.2f} | {ts.min():12.3f} {np.median(ts):5.3f} "
              f"{np.quantile(ts, 0.9):5.3f} {ts.max():5.3f} | {max(diffs):28.2e} | {flips:30d} | {capped}")


if __name__ == "__main__":
    main()
