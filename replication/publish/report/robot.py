"""The robot chapter (``book/robot.md``): the simulated NAO's body, its cross-check against
qibullet's model, the torque caps, perception, reaching, the border's margins and the walk."""
from __future__ import annotations

import numpy as np

from ...core.roles import PAPER_DISTANCES_CM
from .page import Page
from .common import design_facts
from . import tables
from .format import at_most


def modelling_choices(ctx) -> list[tuple[str, str, str]]:
    """Every modelling choice of the simulated robot: (choice, basis, status) -- the body model's
    own, then those it shares with the deviations table, drawn from that table's registry
    (:func:`replication.publish.report.deviations.robot_rows`) so that each is written once."""
    from ...robot.body import MASS_SOURCE, ROBOT_VERSION
    from .deviations import robot_rows

    return [
        ("Link lengths, masses, arm/head limits, cameras", "Aldebaran documentation", "published"),
        ("Leg joint limits", "Aldebaran V4 values as recalled", "approximate"),
        ("Collision shapes", "boxes, capsules, spheres", "this replication"),
        ("Centres of mass", "Aldebaran's published table", "published"),
        (f"Robot version {ROBOT_VERSION} (link masses; body.ROBOT_VERSION)", MASS_SOURCE,
         "OPEN (the paper does not say; V5's table in body.MASS_TABLES)"),
        ("Solid body: arm-chest, hand-head, arm-arm, arm-thigh contacts", "torso box on its own link (TorsoShell)",
         "this replication"),
        ("Motor torque and velocity limits", "SoftBank's NAO model (qibullet 1.4.6)", "published"),
        ("Fixed-base reach evaluated kinematically", "validated against the dynamic reach", "this replication"),
        ("Experiment 1 posture: standing, torso held", "same geometry as Exp. 2's stance", "OPEN"),
        ("Depth: solid angle of colour-segmented pixels", "familiar size, paper §3", "this replication"),
        ("Gaze: head servo on the ball, camera search", "NAO tracks with the head", "this replication"),
    ] + robot_rows(ctx)


def _verdict(row, d):
    return "reached" if d < row["success_border_cm"] else "missed"


def page(ctx) -> Page:
    """Facts and tables of the robot chapter, all measured in the simulator as the page is built."""
    import pandas as pd

    from ...robot import actuators, body, crosscheck, margins, perception, reach, sim

    page = Page(figures=("fig-robot-views", "fig-depth", "fig-envelope", "fig-walk"))
    f = page.facts
    rd = ctx.robot_data
    t = rd["trials"]
    true, est = np.array(t["true_cm"]), np.array(t["estimate_cm"])
    rel = est / true - 1
    f["mass"] = round(body.total_mass(), 3)
    f["arm_mm"] = round(1000 * body.ARM_LENGTH_X, 2)
    f["ball_r_cm"] = 100 * sim.BALL_RADIUS
    f["ball_below_cm"] = ctx.cfg.robot.ball_below_shoulder_cm
    f["n_trials"] = len(true)
    f["bias_pct"] = round(100 * rel.mean(), 2)
    f["sd_pct"] = round(100 * rel.std(ddof=1), 2)
    f["max_abs_pct"] = round(100 * np.abs(rel).max(), 2)
    f["est_dir"] = "too far (over-estimates)" if rel.mean() > 0 else "too near (under-estimates)"
    f["border"] = round(rd["reach_border_cm"], 2)
    f["largest_ok"] = rd["largest_successful_probe_cm"]
    w = rd["walk"]
    f["walk_n"] = w["n_steps"]
    f["walk_cmd"] = w["commanded_step_cm"]
    f["walk_step"] = round(w["achieved_step_cm"], 2)
    f["walk_drift"] = round(w["drift_cm"], 2)
    f["walk_heading"] = round(w["heading_change_deg"], 2)
    f["walk_fell"] = "fell" if w["fell"] else "did not fall"

    tol = ctx.cfg.protocol.success_tolerance_cm
    margin_rows = margins.cached_reach_margins(ctx.cache_dir, tolerance_cm=tol,
                                               ball_below_cm=ctx.cfg.robot.ball_below_shoulder_cm)
    below = ctx.cfg.robot.ball_below_shoulder_cm
    paths = margins.cached_reach_paths(ctx.cache_dir, tolerance_cm=tol, ball_below_cm=below)
    f["n_path_targets"] = len(paths)
    f["path_d_lo"] = min(r["distance_cm"] for r in paths)
    f["path_d_hi"] = max(r["distance_cm"] for r in paths)
    f["n_laterals"] = len({r["lateral_cm"] for r in paths})
    f["path_diff_max"] = f"{max(r['palm_difference_cm'] for r in paths):.4f}"
    f["path_agree"] = ("agree" if all(r["same_success"] and r["same_contact"] for r in paths)
                       else "do NOT all agree")
    f["actuators"] = body.actuator_summary().replace(" N m", " N·m").replace("-", "–")
    f["command_speed"] = body.COMMAND_SPEED_RAD_S
    f["reach_s"] = reach.REACH_SECONDS
    here = tables.ball_height_margins(ctx)
    borders = tables.borders(ctx)
    f["success_border"] = borders["arm_success"]["value (cm)"]
    f["training_border"] = borders["training_success"]["value (cm)"]
    f["err23_robot"] = round(here["robot_error_cm"], 2)
    level = margin_rows[0]
    f["level_border"] = round(level["success_border_cm"], 2)
    f["level_err23_robot"] = round(level["robot_error_cm"], 2)
    f["tol"] = tol
    d4, d5 = PAPER_DISTANCES_CM[3:5]  # the paper's two far distances
    f["here_23_26"] = f"{_verdict(here, d4)} at {d4:g} cm and {_verdict(here, d5)} at {d5:g} cm"
    f["level_23"] = _verdict(level, here["error_at_cm"])
    f["err_at"] = f"{here['error_at_cm']:g}"
    _prose(f, ctx, rd["config"])

    _crosscheck(f, page, crosscheck.crosscheck(crosscheck.load_reference()), body)
    cap_rows = _caps(f, actuators.cached_cap_effects(ctx.cache_dir, ball_below_cm=below))
    _gaze(f, perception.cached_gaze_check(ctx.cache_dir, ball_below_cm=below), body)

    page.table("body", pd.DataFrame(body.PARAMETER_TABLE, columns=["quantity", "value", "unit", "source"]),
               "The simulated NAO's body: each quantity, its value and unit, and its source")
    caps_columns = {  # in this order (the cached rows' keys come back sorted)
        "distance_cm": "ball (cm)", "joints_at_cap": "joints at their torque cap (time)",
        "settling_s": "palm settles (s)", "settling_raised_s": "… caps x10 (s)",
        "hand_error_cm": "hand error (cm)", "hand_error_raised_cm": "… caps x10 (cm)",
        "max_torque_raised_nm": "largest torque, caps x10 (N·m)"}
    page.table("caps", pd.DataFrame(cap_rows)[list(caps_columns)].rename(columns=caps_columns).round(3),
        "Where the torque caps bind: reaches on the fixed base with the real caps and with every cap raised tenfold")
    page.table("probes", pd.DataFrame(rd["border_probes"])[["target_cm", "palm_ahead_cm", "hand_error_cm", "success"]].rename(columns={
        "target_cm": "ball (cm)", "palm_ahead_cm": "palm ahead of shoulder (cm)",
        "hand_error_cm": "hand error (cm)", "success": "success"}).round(2),
        "Reaches around the border: ball distance, how far the palm got and the hand error (cm), and whether it succeeded")
    page.table("margins", pd.DataFrame(margin_rows).rename(columns={
        "ball_below_shoulder_cm": "ball below shoulder (cm)", "success_border_cm": "success border (cm)",
        "error_at_cm": "error at (cm)", "robot_error_cm": "robot's error (cm)",
        "geometric_border_cm": "palm ahead, far target (cm)"}).round(2),
        "Reach margins per ball height: the success border and the best pose's hand error (cm)", scroll=True)
    page.table("trials", pd.DataFrame({label: t[k] for k, label in (
        ("true_cm", "true distance (cm)"), ("estimate_cm", "estimate (cm)"), ("camera", "camera"), ("reached", "reached"),
        ("hand_error_cm", "hand error (cm)"), ("success", "success"))}).head(12).round(3),
               "The first recorded training trials: true distance and estimate (cm), camera, whether it reached, hand error (cm) and success")
    page.table("choices", pd.DataFrame(modelling_choices(ctx), columns=["choice", "basis", "status"]),
               "Every modelling choice of the simulated robot, its basis and status")
    return page


def _prose(f: dict, ctx, data_cfg: dict) -> None:
    """The simulator's settings the prose names (each read where it is set)."""
    import inspect

    from ...robot import body, margins, mesh, perception, sim

    f["time_step"] = f"1/{round(1 / sim.TIME_STEP)}"
    f["arm_parts"] = " + ".join(f"{1000 * x:g}" for x in (body.UPPER_ARM_LENGTH, body.LOWER_ARM_LENGTH, body.HAND_OFFSET_X))
    f["paper_border"] = design_facts(ctx.cfg)["paper_border"]
    f["image_size"] = " × ".join(map(str, perception.IMAGE_SIZE))
    f["search_size"] = " × ".join(map(str, perception.SEARCH_IMAGE_SIZE))
    f["fov"] = f"{body.CAMERA_HFOV_DEG:g}° × {body.CAMERA_VFOV_DEG:g}°"
    f["data_lo"] = f"{data_cfg['distance_low_cm']:g}"
    f["data_hi"] = f"{data_cfg['distance_high_cm']:g}"
    f["jitter"] = f"{data_cfg['lateral_jitter_cm']:g}"
    f["reach_up_to"] = f"{data_cfg['reach_up_to_cm']:g}"
    f["mesh_vertices"] = f"{10 * 4 ** mesh.BALL_MESH_SUBDIVISIONS + 2:,}"  # an icosphere's vertices
    f["bisect_cm"] = f"{inspect.signature(margins.success_border_cm).parameters['resolution_cm'].default:g}"
    f["n_targets"] = len(ctx.cfg.reach.action_values())
    f["step_counts"] = design_facts(ctx.cfg)["step_counts"]


def _crosscheck(f: dict, page: Page, cc: dict, body) -> None:
    """This URDF against qibullet's NAO model (:mod:`replication.robot.crosscheck`)."""
    import pandas as pd

    ccs = cc["summary"]
    f["cc_links"] = ccs["mass_carrying_links_matched"]
    f["cc_unmatched"] = len(ccs["unmatched"])
    f["cc_origin"] = at_most(ccs['worst_origin_mm'], "mm")
    f["cc_limit"] = f"{ccs['worst_limit_deg']:.2f}"
    f["cc_actuator"] = f"{100 * ccs['worst_actuator_rel']:.2f}"
    f["cc_frames"] = ccs["fk_frames"]
    f["cc_poses"] = ccs["fk_poses"] - 1
    f["cc_fk"] = f"{ccs['worst_fk_mm']:.2f}"
    off = [r for r in cc["fk"] if r["max_mm"] > 1e-3]
    f["cc_fk_where"] = ("; ".join(f"{r['role']}: {r['max_mm']:.2f} mm, qibullet's right palm offset differs from its left one and from Aldebaran's HandOffsetZ"
                                  if r["role"] == "RHand" else f"{r['role']}: {r['max_mm']:.2f} mm" for r in off)
                        or "no frame differs")
    f["cc_com"] = f"{ccs['worst_com_mm']:.2f}"
    f["robot_version"] = body.ROBOT_VERSION
    f["mass_source"] = body.MASS_SOURCE
    f["cc_mass_ref"] = f"{ccs['mass_ref_kg']:.3f}"
    f["cc_mass_ours"] = f"{ccs['mass_ours_kg']:.3f}"
    md = sorted({(r["ours"].lstrip("LR") if r["ours"][:1] in "LR" and r["ours"][1:2].isupper() else r["ours"]):
                 100 * (r["mass"][0] / r["mass"][1] - 1) for r in cc["links"]}.items(), key=lambda kv: -abs(kv[1]))[:3]
    f["cc_mass_diffs"] = ", ".join(f"{k} {v:+.0f} %" for k, v in md)
    f["cc_inertia_min"] = f"{ccs['inertia_ratio_min']:.2f}"
    f["cc_inertia_max"] = f"{ccs['inertia_ratio_max']:.2f}"
    f["cc_inertia_median"] = f"{ccs['inertia_ratio_median']:.2f}"
    page.table("links", pd.DataFrame([{"role (joint that moves it)": r["role"], "ours": f"`{r['ours']}`",
                                       "qibullet": f"`{r['ref']}`",  # the models' link names: code
                                       "mass ours (kg)": r["mass"][0], "mass qibullet (kg)": r["mass"][1],
                                       "CoM difference (mm)": r["com_mm"],
                                       "inertia ours / qibullet (xx, yy, zz)": ", ".join(f"{x:.2f}" for x in r["inertia_diag_ratio"])}
                                      for r in cc["links"]]).round(4),
               "Every mass-carrying link matched by role: masses (kg), centre-of-mass difference (mm) and inertia ratios against qibullet's NAO model",
               scroll=True)


def _caps(f: dict, cap_rows: list) -> list:
    """Where NAO's torque caps bind (:func:`replication.robot.actuators.cap_effects`)."""
    f["cap_dists"] = ", ".join(f"{r['distance_cm']:g}" for r in cap_rows)
    f["cap_n"] = len(cap_rows)
    f["cap_n_bind"] = sum(r["joints_at_cap"] != "none" for r in cap_rows)
    bind = sorted({part.split()[0] for r in cap_rows if r["joints_at_cap"] != "none" for part in r["joints_at_cap"].split(", ")})
    f["cap_joints"] = ", ".join(bind) or "none"
    slow = [1000 * (r["settling_s"] - r["settling_raised_s"]) for r in cap_rows]
    f["cap_slow_lo"] = f"{min(slow):.0f}"
    f["cap_slow_hi"] = f"{max(slow):.0f}"
    f["cap_err"] = at_most(max(abs(r['hand_error_cm'] - r['hand_error_raised_cm']) for r in cap_rows), "cm")
    return cap_rows


def _gaze(f: dict, gaze: list, body) -> None:
    """Where the head pitch limit keeps the ball off the image centre (``perception.gaze_check``)."""
    lim = [r["distance_cm"] for r in gaze if r["pitch_at_limit"]]
    checked = ", ".join(f"{r['distance_cm']:g}" for r in gaze)
    off_px = max((r["off_centre_px"] for r in gaze if r["pitch_at_limit"]), default=0.0)
    pitch_max = body.HEAD_LIMITS_DEG["HeadPitch"][1]
    f["gaze_limit"] = (f"at {min(lim):g}–{max(lim):g} cm (of the {checked} cm checked) the head pitch sits at "
                       f"its {pitch_max}° limit and the ball stays up to {off_px:.0f} px off the image centre"
                       if lim else "the head pitch stays within its limits at every distance checked")
    f["gaze_err"] = f"{max(abs(r['estimate_error_percent']) for r in gaze):.2f}"
