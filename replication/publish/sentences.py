"""The scorecard in words: one sentence per claim saying what was found, with units, and for a
*partially* which part held; and the landing page's opening sentences.

Pure functions over scorecard rows (:mod:`replication.study.scorecard`): every number in the sentences
is read from the row's ``value``, and the wording is chosen from the numbers (no "at most 0.0").

It also holds the reader's names of every open choice and coded value (:data:`CHOICE_LABELS`,
:data:`VALUE_LABELS`, :func:`choice_text`, :func:`reading_text`), which every table of choices shares.
"""
from __future__ import annotations

from ..core.roles import PAPER_BORDER_CM
from ..study.views import as_results, plain
from ..study.scorecard import ALL_CASES_PERCENT, DECISION_LEVEL, HALF, HIGH_RATE, LOW_RATE, MOST, PARTIAL


def _pct(x) -> str:
    return "—" if x is None else f"{x:.0f} %" if abs(x - round(x)) < 0.05 else f"{x:.1f} %"


def _and(xs) -> str:
    xs = list(xs)
    return " and ".join(xs) if len(xs) <= 2 else ", ".join(xs[:-1]) + " and " + xs[-1]


def _cm_list(xs) -> str:
    return _and(f"{x:g}" for x in xs)


def _rates(d: dict) -> str:
    """``{"near (13, 15 cm)": [95, 90]}`` -> ``"95 % and 90 % at 13 and 15 cm"``."""
    (key, vals), = d.items()
    where = key[key.index("(") + 1:key.index(")")].replace(" cm", "").split(", ")
    return f"{_and(_pct(v) for v in vals)} at {_and(where)} cm"


def _border(v, verdict):
    if v is None:
        return "this body's measured border is not recorded"
    unit = v["modal border unit (true cm)"]
    share = v["share of seeds near the reference"]
    where = "no seed has a border" if unit is None else \
        f"the most common border unit spans {unit[0]:.1f}–{unit[1]:.1f} cm (true distance)"
    ref = (f"this body's measured border ({v['reference border (cm)']:.2f} cm)"
           if v.get("body border (cm)") is not None and v["reference border (cm)"] == v["body border (cm)"]
           else f"the paper's {PAPER_BORDER_CM:g} cm")
    s = (f"{where}; {share:.0%} of seeds put it within one input unit ({v['input unit (true cm)']:.2f} cm) "
         f"of {ref}")
    if verdict == PARTIAL:
        s += f" — more than {HALF:.0%}, fewer than the {MOST:.0%} the rule asks"
    return s


def _pattern(v, verdict):
    near, far = [(k, x) for k, x in v.items()]
    s = f"reached {_rates(dict([near]))} (near) and {_rates(dict([far]))} (far)"
    if verdict == PARTIAL:
        ok_near = all(x >= HIGH_RATE for x in near[1])
        s += (f" — the near part held (≥ {HIGH_RATE:g} %), the far part did not (≤ {LOW_RATE:g} % asked)"
              if ok_near else
              f" — the far part held (≤ {LOW_RATE:g} %), the near part did not (≥ {HIGH_RATE:g} % asked)")
    return s


def _became(v, verdict):
    parts, held = [], []
    for d, x in v.items():
        parts.append(f"{d}: {_pct(x['Exp. 1'])} before walking, {_pct(x['Exp. 2'])} after")
        lo1, hi1 = x["Exp. 1 CI"]
        lo2, hi2 = x["Exp. 2 CI"]
        ok = hi1 is not None and hi1 < DECISION_LEVEL and lo2 is not None and lo2 > DECISION_LEVEL
        held.append((d, ok))
    s = "reach rate at the far distances — " + "; ".join(parts)
    if verdict == PARTIAL:
        yes = [d for d, ok in held if ok]
        no = [d for d, ok in held if not ok]
        s += (f" — held at {', '.join(yes)} (intervals clear of {DECISION_LEVEL:g} % on both sides), "
              f"not at {', '.join(no)}")
    return s


def _kept(v, verdict):
    kept, lost, shaky = v["reached in Exp. 1 (cm)"], v["given up in Exp. 2 (cm)"], v["uncertain (cm)"]
    if not kept:
        return "no distance was reached on more than half of the trials in Exp. 1"
    if lost:
        return f"of the distances reached in Exp. 1 ({_cm_list(kept)} cm), {_cm_list(lost)} cm fell below {DECISION_LEVEL:g} % in Exp. 2"
    if shaky:
        return (f"every distance reached in Exp. 1 ({_cm_list(kept)} cm) is still reached on average, but at "
                f"{_cm_list(shaky)} cm the interval reaches below {DECISION_LEVEL:g} %")
    return f"every distance reached in Exp. 1 ({_cm_list(kept)} cm) is still reached, intervals above {DECISION_LEVEL:g} %"


def _walking(v, verdict):
    succ, d = v["success % per distance"], v["distances"]
    held = v["distances where it holds"]
    s = "successful walk-and-reach: " + "; ".join(f"{_pct(x)} at {y:g} cm" for x, y in zip(succ, d))
    if verdict == PARTIAL:
        s += (f" — held (≥ {ALL_CASES_PERCENT:g} %) at {_cm_list(held)} cm, "
              f"not at {_cm_list([y for y in d if y not in held])} cm")
    return s


def _length(v, verdict, ci):
    m = v["median settle step"]
    never = v["seeds never settled"]
    if m is None:
        return f"the border did not settle before the end of training in most seeds ({never} of {v['seeds']})"
    s = f"the border settles after a median of {m:,.0f} steps"
    if ci and None not in ci:
        s += f" (95 % interval {ci[0]:,.0f}–{ci[1]:,.0f})"
    s += f" of {v['of']:,}"
    if never:
        s += f"; {never} of {v['seeds']} seeds never settle"
    if verdict == PARTIAL:
        s += " — fewer steps than the paper's 50,000 suffice"
    return s


_TEXT = {"border": _border, "exp1_pattern": _pattern, "exp2_became_reachable": _became,
         "exp2_near_space_kept": _kept, "exp2_walking_enabled": _walking}


def finding(row: dict) -> str:
    """What was found for one scorecard row, as a sentence with units (untestable: why)."""
    v = row.get("value")
    if row["verdict"] == "untestable" or v is None:
        rule = row.get("rule", "")
        return "not testable: " + (rule.split(": ", 1)[1] if rule.startswith("untestable") and ": " in rule else rule)
    if row["id"] == "training_length":
        text = _length(v, row["verdict"], row.get("ci95"))
    elif row["id"] in _TEXT:
        text = _TEXT[row["id"]](v, row["verdict"])
    else:
        return str(v)
    return text[0].upper() + text[1:] + "."


def verdict_counts(rows) -> dict:
    out = {}
    for r in rows:
        out[r["verdict"]] = out.get(r["verdict"], 0) + 1
    return out


#: Human names of the open choices (``config.open_choices`` fields), for tables and the explorer.
CHOICE_LABELS = {
    "coding.out_of_range": "input outside the coded range",
    "coding.high_cm": "input coding: farthest distance (cm)",
    "coding.n_units": "input units",
    "reach.action_offset": "reach actions: first action (cm)",
    "reach.hidden_units": "reach net: hidden units",
    "reach.temperature_floor_fraction": "reach net: temperature floor",
    "reach.reward_reading": "reach reward: reading of Eq. (3)",
    "walk.action_offset": "walk actions: first action (steps)",
    "walk.hidden_units": "walk net: hidden units",
    "walk.temperature_floor_fraction": "walk net: temperature floor",
    "walk.reward_reading": "walk reward: reading of Eq. (3)",
    "body.step_length_cm": "step length (cm)",
    "body.estimate_rel_bias": "depth estimate: relative bias",
    "body.estimate_rel_sd": "depth estimate: relative noise (SD)",
    "body.hand_error_sd_cm": "hand error SD (cm)",
    "body.estimate_calibration": "depth estimate: calibration error",
    "training.exp2_steps": "Exp. 2 training steps",
    "training.distance_low_cm": "Exp. 1 train: nearest ball (cm)",
    "training.distance_high_cm": "Exp. 1 train: farthest ball (cm)",
    "training.exp2_distance_low_cm": "Exp. 2 train: nearest ball (cm)",
    "training.exp2_distance_high_cm": "Exp. 2 train: farthest ball (cm)",
    "training.exp2_reach_input": "Exp. 2: reach net reads the input",
    "training.exp2_reach_from_exp1": "Exp. 2 reuses the Exp. 1 reach net",
    "training.exp2_restart_reach_schedule": "Exp. 2 restarts reach schedule",
    "training.walk_reward": "walk net's reward",
    "training.reach_error": "reach error: continuous or binned",
    "protocol.distance_anchor": "test distances placed",
    "protocol.decision_rule": "decision rule (Q-values to reach)",
    "protocol.threshold_fraction": "threshold (share of reward scale)",
    "protocol.success_tolerance_cm": "success tolerance (cm)",
    "protocol.decision_temperature": "decision temperature",
    "protocol.noise_mechanism": "\"20 % random variation\"",
    "execute_reach_for_ball": "reach for the ball executed in the simulator",
}

#: Human names of values that are codes.
VALUE_LABELS = {
    "border": "by this robot's border", "printed": "at the printed cm",
    "as_described": "as described in the text", "as_printed": "as printed", "exact_hit": "exact hit only",
    "max_q_threshold": "best Q above a threshold", "softmax_reach_vs_rest": "softmax, reach vs rest",
    "coin": "fair coin on 20 %", "flip": "decision flipped on 20 %", "none": "none",
    "pre_walk": "before walking", "post_walk": "after walking", "steps_needed": "steps the distance needs",
    "shared_reach_reward": "the reach reward, shared", "continuous": "continuous", "binned": "binned",
    "edge": "clamped to the edge unit", "True": "yes", "False": "no", "None": "from the reward scale",
}


def choice_text(choice: str) -> str:
    """A swept choice as a reader reads it: a config key's name (:func:`choice_label`), or a joint
    choice's own label as written."""
    return choice_label(choice) if "." in choice and " " not in choice else choice


def reading_text(value: str) -> str:
    """A swept value as a reader reads it: each ``key=value`` part of a joint reading in words
    (``reach.hidden_units=5`` -> "hidden units H: 5"), a single value by :func:`value_label`."""
    parts = [p.strip() for p in str(value).split(", ")]
    if all("=" in p for p in parts):
        out = []
        for p in parts:
            k, v = p.split("=", 1)
            key = k if "." in k else next((f for f in CHOICE_LABELS if f.endswith("." + k)), k)
            out.append(f"{choice_text(key) if '.' in key else key.replace('_', ' ')}: {value_label(v)}")
        return "; ".join(out)
    return value_label(value)


def choice_label(field: str) -> str:
    """A reader's name for an open choice (its config key in parentheses is left to the caller)."""
    return CHOICE_LABELS.get(field, field.split(".")[-1].replace("_", " "))


def value_label(value) -> str:
    """A reader's name for a choice's value: codes in words, booleans as yes/no, numbers as given."""
    s = str(value)
    return VALUE_LABELS.get(s, s)


def placement_sentence(distances_cm, roles, best_hand_error_cm, lateral_grid_cm, tolerance_cm: float) -> str:
    """Where the ball's placement decides the walking-enabled outcome, worded from the smallest
    hand error any reach achieves after each step count at each test distance and lateral offset
    (``exp2_walking_enabled.best_hand_error_cm``, steps x distances x offsets): the border
    distance's best standing errors at every offset and the fewest steps after which some reach
    succeeds at every offset, then every distance and offset at which no reach succeeds standing
    (below ``tolerance_cm``: the paper's "< 1 cm")."""
    if best_hand_error_cm is None:
        return "the analytic stand-in has no sideways offsets: its error model does not depend on placement"
    d = [float(x) for x in distances_cm]
    grid = [float(y) for y in lateral_grid_cm]
    best = [[[float(e) for e in row] for row in per_n] for per_n in best_hand_error_cm]
    offs = " / ".join(f"{y:+g}" for y in grid)
    parts = []
    for i, r in enumerate(roles):
        if r != "border":
            continue
        standing = best[0][i]
        errs = " / ".join(f"{e:.4f}" for e in standing)
        fails = sum(e >= tolerance_cm for e in standing)
        how = ("no reach from where the robot stands succeeds" if fails == len(standing) else
               "a reach from where the robot stands succeeds at every offset" if fails == 0 else
               f"a reach from where the robot stands fails at {fails} of the {len(standing)} offsets")
        text = (f"at the border distance ({d[i]:g} cm) {how} (the best misses the ball by {errs} cm at the "
                f"sideways offsets {offs} cm)")
        steps = next((n for n in range(1, len(best)) if all(e < tolerance_cm for e in best[n][i])), None)
        if fails and steps is not None:
            where = "there" if fails == len(standing) else "at those offsets"
            text += (f", while after {steps} step{'s' if steps > 1 else ''} some reach succeeds at every offset: "
                     f"{where} a trial succeeds only if the walking network chooses to step")
        parts.append(text)
    blocked = [(d[i], [grid[j] for j, e in enumerate(row) if e >= tolerance_cm]) for i, row in enumerate(best[0])]
    blocked = [(x, ys) for x, ys in blocked if ys]
    if blocked:
        where = _and(f"{x:g} cm (offset{'s' if len(ys) > 1 else ''} {', '.join(f'{y:+g}' for y in ys)} cm)"
                     for x, ys in blocked)
        parts.append(f"standing, no reach gets within {tolerance_cm:g} cm at {where}")
    else:
        parts.append(f"standing, some reach gets within {tolerance_cm:g} cm at every test distance and offset")
    return "; ".join(parts)


#: Exp. 2's hand error must exceed Exp. 1's by this much (cm) for a distance to be named: below
#: it the two differ only by the executed palm's settling, not by the chosen command.
HIGHER_ERROR_CM = 0.005
#: The sentence gives how far the executed palm ends from its target to two decimals (cm), never
#: less than this: "within 0.00 cm" would claim an exactness the settling does not have.
SETTLE_FLOOR_CM = 0.01


def hand_error_sources_sentence(results) -> str:
    """Why Exp. 1 and Exp. 2 (walking enabled) report different hand errors for the same balls,
    worded from ``results``: Exp. 1's (``presentations.hand_error_cm_reaching_for_ball``) is the
    reaching skill aimed at the ball's own centre -- the network only decides whether to reach --
    while with walking enabled the reach network chooses the target from its grid of reach
    commands (``reach.action_bin`` apart), one command per input unit, so a ball inside the arm is
    reached at that command's distance.  Names the distances the robot does not walk at (mean
    steps chosen 0) where the arm reaches the ball itself (every Exp. 1 reach for it succeeds:
    ``presentations.success_reaching_for_ball_percent`` 100) but the chosen command misses it by
    more (Exp. 2's error at least :data:`HIGHER_ERROR_CM` above Exp. 1's) and every seed chose the
    same target on average over its trials (the per-seed means are equal, so the sentence does not
    word a mix of targets as one), and
    how far the executed palm ends from the command's target (at least :data:`SETTLE_FLOOR_CM`, the
    precision the sentence gives)."""
    res = as_results(results)
    d = [float(x) for x in res.distances_cm]
    exp1 = [float(sum(row) / len(row)) for row in plain(res.presentations.hand_error_cm_reaching_for_ball)]
    exp1_ok = [float(p) == 100.0 for p in plain(res.presentations.success_reaching_for_ball_percent)]
    w = res.exp2_walking_enabled
    target = [float(t) for t in plain(w.reach_target_cm.mean)]
    per_seed = plain(w.reach_target_cm.per_seed)
    one_target = ([True] * len(d) if per_seed is None else
                  [max(col) - min(col) < 1e-9 for col in zip(*[[float(t) for t in row] for row in per_seed])])
    err2 = [float(e) for e in plain(w.reach_error_cm.mean)]
    steps = [float(n) for n in plain(w.steps_chosen.mean)]
    c = res.coding
    unit = (float(c.high_cm) - float(c.low_cm)) / int(c.n_units)
    base = ("Experiment 1's hand error is the reaching skill's, aimed at the ball's own centre (the "
            "network decides only whether to reach); with walking enabled the reach network also "
            f"chooses where to reach, from reach commands {float(res.meta.config['reach']['action_bin']):g} cm "
            f"apart, one command for all balls whose estimates share an input unit ({unit:.2f} cm wide)")
    rows = [(x, e1, t, e2) for x, e1, t, e2, n, ok, same in zip(d, exp1, target, err2, steps, exp1_ok, one_target)
            if n == 0.0 and ok and same and e2 >= e1 + HIGHER_ERROR_CM]
    if not rows:
        return base + "."
    one = len(rows) == 1
    settle = max(abs(abs(x - t) - e2) for x, _e1, t, e2 in rows)
    return (base + f". At {_cm_list(r[0] for r in rows)} cm, where the robot does not walk, the arm "
            f"reaches the ball itself ({_and(f'{r[1]:.2f}' for r in rows)} cm in Experiment 1), but "
            f"the chosen target{' is' if one else 's are'} {_cm_list(r[2] for r in rows)} cm, "
            f"{_and(f'{abs(r[0] - r[2]):.2f}' for r in rows)} cm from the ball: hence the "
            f"{_and(f'{r[3]:.2f}' for r in rows)} cm hand error Experiment 2 reports there (the "
            f"executed palm ends within {max(settle, SETTLE_FLOOR_CM):.2f} cm of its target).")


def steps_sentence(distances, steps_correct_percent) -> str:
    """Where the walking network picks the number of steps each ball needs where it stands (its
    sideways offset too), worded by value: names the distances where it does not, and says
    "never" for 0 %."""
    pairs = [(d, float(p)) for d, p in zip(distances, steps_correct_percent) if p is not None]
    short = [(d, p) for d, p in pairs if p < 99.95]
    if not short:
        return ("The walking network picks the number of steps each test ball needs, where it stands, in every "
                "(seed, trial) cell.")
    def one(d, p):
        return (f"never at {d:g} cm" if p < 0.05 else f"in {_pct(p)} of cells at {d:g} cm")
    full = [d for d, p in pairs if p >= 99.95]
    text = ("The walking network picks the number of steps the ball needs, where it stands, "
            + "; ".join(one(d, p) for d, p in short))
    if full:
        text += f", and always at {_cm_list(full)} cm"
    return text + "."
