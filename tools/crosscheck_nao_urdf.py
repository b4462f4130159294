"""Compare the project's NAO URDF with a reference URDF given by the user (e.g. qibullet's).

Usage::

    pip download --no-deps qibullet==1.4.6 -d /tmp/q && unzip -p /tmp/q/qibullet-*.whl \\
        qibullet/robot_data/nao.urdf > /tmp/nao.urdf
    .venv/bin/python tools/crosscheck_nao_urdf.py /tmp/nao.urdf

The reference is parsed as XML only (its meshes and installers are never opened).  Prints, for
every joint and link both files name: joint origins, axes, limits, efforts and velocities;
link masses and centres of mass; and forward kinematics of shared frames at the zero pose.
Not part of CI (the reference file comes from the network).
"""
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from replication.robot import body  # noqa: E402


def _vec(text, default="0 0 0"):
    return np.array([float(x) for x in (text or default).split()])


def _rot(rpy):
    r, p, y = rpy
    Rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    Ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    Rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def parse(root):
    joints, links = {}, {}
    for j in root.findall("joint"):
        o = j.find("origin")
        lim = j.find("limit")
        ax = j.find("axis")
        joints[j.get("name")] = {
            "type": j.get("type"), "parent": j.find("parent").get("link"), "child": j.find("child").get("link"),
            "xyz": _vec(o.get("xyz") if o is not None else None), "rpy": _vec(o.get("rpy") if o is not None else None),
            "axis": _vec(ax.get("xyz")) if ax is not None else None,
            "lower": float(lim.get("lower")) if lim is not None and lim.get("lower") else None,
            "upper": float(lim.get("upper")) if lim is not None and lim.get("upper") else None,
            "effort": float(lim.get("effort")) if lim is not None and lim.get("effort") else None,
            "velocity": float(lim.get("velocity")) if lim is not None and lim.get("velocity") else None}
    for link in root.findall("link"):
        inert = link.find("inertial")
        if inert is None:
            continue
        o = inert.find("origin")
        links[link.get("name")] = {"mass": float(inert.find("mass").get("value")),
                                   "com": _vec(o.get("xyz") if o is not None else None)}
    return joints, links


def frame_position(joints, link):
    """Position of ``link``'s frame in the root frame at the zero pose."""
    by_child = {j["child"]: j for j in joints.values()}
    chain = []
    while link in by_child:
        j = by_child[link]
        chain.append(j)
        link = j["parent"]
    pos, R = np.zeros(3), np.eye(3)
    for j in reversed(chain):
        pos = pos + R @ j["xyz"]
        R = R @ _rot(j["rpy"])
    return pos


def main(path):
    ref_j, ref_l = parse(ET.parse(path).getroot())
    our_j, our_l = parse(ET.fromstring(body.urdf_text()))
    print(f"reference: {path}\n\njoints (revolute, in both): origin mm | axis | limits deg | effort, velocity")
    worst = {"origin_mm": 0.0, "limit_deg": 0.0, "actuator_rel": 0.0, "com_mm": 0.0}
    for name in sorted(set(ref_j) & set(our_j)):
        a, b = our_j[name], ref_j[name]
        if a["type"] != "revolute":
            continue
        d = 1000 * float(np.max(np.abs(a["xyz"] - b["xyz"])))
        lim = max(abs(math.degrees((a["lower"] or 0) - (b["lower"] or 0))),
                  abs(math.degrees((a["upper"] or 0) - (b["upper"] or 0))))
        worst["origin_mm"] = max(worst["origin_mm"], d)
        worst["limit_deg"] = max(worst["limit_deg"], lim)
        if a["effort"] and b["effort"] and a["velocity"] and b["velocity"]:
            worst["actuator_rel"] = max(worst["actuator_rel"], abs(a["effort"] / b["effort"] - 1),
                                        abs(a["velocity"] / b["velocity"] - 1))
        print(f"  {name:16s} {d:7.3f} | {'same' if np.allclose(a['axis'], b['axis'], atol=1e-3) else 'DIFF':4s} | "
              f"{lim:6.2f} | ours {a['effort']}, {a['velocity']}; ref {b['effort']}, {b['velocity']}")
    print("\nlinks (in both): mass kg ours / ref | CoM difference mm")
    for name in sorted(set(ref_l) & set(our_l)):
        a, b = our_l[name], ref_l[name]
        worst["com_mm"] = max(worst["com_mm"], 1000 * float(np.linalg.norm(a["com"] - b["com"])))
        print(f"  {name:16s} {a['mass']:.4f} / {b['mass']:.4f} | {1000 * np.linalg.norm(a['com'] - b['com']):6.1f}")
    print("\nforward kinematics at the zero pose (mm from the torso frame), frames in both:")
    for name in sorted((set(our_l) | {j['child'] for j in our_j.values()}) & ({j['child'] for j in ref_j.values()})):
        try:
            a, b = frame_position(our_j, name), frame_position(ref_j, name)
        except KeyError:
            continue
        print(f"  {name:16s} {1000 * np.linalg.norm(a - b):8.3f}")
    print(f"\nworst joint-origin difference {worst['origin_mm']:.3f} mm; worst limit difference "
          f"{worst['limit_deg']:.2f} deg; total mass ours {sum(v['mass'] for v in our_l.values()):.3f} kg, "
          f"ref {sum(v['mass'] for v in ref_l.values()):.3f} kg")
    print(f"worst centre-of-mass difference {worst['com_mm']:.2f} mm; worst actuator (effort, velocity) "
          f"difference {100 * worst['actuator_rel']:.2f} %")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))
