"""What the bench runners need to know about `sage_icp_sim` output made with given flags."""
import math
import re
import subprocess
from pathlib import Path


def has_vertical_angle_error(sim_args):
    """Whether output of `sage_icp_sim ... SIM_ARGS` carries KITTI's vertical-angle error, which
    `sage_icp_kitti`'s default KITTI correction undoes (otherwise it needs --no-kitti-correction;
    simulator/README.md). An explicit --errors list wins over --ideal, in any order, as in the
    simulator."""
    if "--errors" in sim_args:
        sources = sim_args[sim_args.index("--errors") + 1].split(",")
        return "all" in sources or "vertical-angle" in sources
    return "--ideal" not in sim_args


def kitti_correction_flags(sim_args):
    """The `sage_icp_kitti` flags that match the simulator flags."""
    return [] if has_vertical_angle_error(sim_args) else ["--no-kitti-correction"]


def first_step(seq):
    """Distance [m] between the first two exact poses of a simulated sequence: what the car's
    odometer says about its motion at the start (poses.txt when there are no exact poses)."""
    file = seq / "poses_exact.txt" if (seq / "poses_exact.txt").exists() else seq / "poses.txt"
    with open(file) as f:
        a, b = ([float(v) for v in f.readline().split()] for _ in range(2))
    return math.dist((a[3], a[7], a[11]), (b[3], b[7], b[11]))


def exact_scores(build, seq, result):
    """The KITTI metric of the poses file `result` against the sequence's exact trajectory
    (`poses_exact.txt`, written beside the GPS/INS-like `poses.txt` when the ground truth carries
    errors), by `sage_icp_eval` of `build`: {"t_exact": %, "r_exact": deg / 100 m}, or {} when the
    sequence has no exact trajectory."""
    exact = Path(seq) / "poses_exact.txt"
    if not exact.exists():
        return {}
    out = subprocess.run([str(Path(build) / "examples" / "sage_icp_eval"), str(exact), str(result)],
                         capture_output=True, text=True, check=True).stdout
    v = dict(re.findall(r"average_(\w+)=([-\w.]+)", out))
    return {"t_exact": float(v["translation_error_percent"]),
            "r_exact": float(v["rotation_error_deg_per_100m"])}
