"""Compare the project's NAO URDF with a reference NAO model (e.g. qibullet's), link by role.

Usage::

    pip download --no-deps qibullet==1.4.6 -d /tmp/q && unzip -p /tmp/q/qibullet-*.whl \\
        qibullet/robot_data/nao.urdf > /tmp/nao.urdf
    .venv/bin/python tools/crosscheck_nao_urdf.py /tmp/nao.urdf
    .venv/bin/python tools/crosscheck_nao_urdf.py data/robot/qibullet_nao_reference.json
    .venv/bin/python tools/crosscheck_nao_urdf.py /tmp/nao.urdf --extract data/robot/qibullet_nao_reference.json

Prints, each with its source (:mod:`replication.robot.crosscheck`): every joint's origin, axis,
limits, effort and velocity; every mass-carrying link's mass, centre of mass and inertia tensor,
matched by role; forward kinematics of every matched frame at the zero pose and at random poses.
``--extract`` writes the reference's joints and inertials (numbers only, with the file's sha256):
how ``data/robot/qibullet_nao_reference.json`` was made.
"""
import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from replication.robot import crosscheck  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("reference", help="a NAO URDF (parsed as XML) or numbers extracted from one (.json)")
    ap.add_argument("--extract", metavar="OUT.json", help="write the reference's joints and inertials as JSON")
    a = ap.parse_args(argv)
    if not Path(a.reference).is_file():
        sys.exit(f"{a.reference}: no such file (give the path to nao.urdf, see this tool's usage: --help)")
    ref = crosscheck.load_reference(a.reference)
    if a.extract:
        Path(a.extract).write_text(json.dumps(ref, indent=1, sort_keys=True) + "\n")
        print(f"wrote {a.extract}")
        return 0
    crosscheck.report(ref)
    return 0


if __name__ == "__main__":
    sys.exit(main())
