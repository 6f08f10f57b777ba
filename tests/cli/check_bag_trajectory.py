"""Checks that `incline localize --bag` followed the robot: the trajectory
(TUM) has at least MIN_STEPS poses, no step between consecutive estimates
is longer than MAX_STEP_M, and its path stays within MAX_OFF_M of the
odometry's shape (the run folder's odometry.csv, both starting at the same
pose)."""
import sys

import numpy as np


def check(trajectory, odometry, min_steps, max_step, max_off):
    """Returns (a one-line summary, the problems found: empty when it followed)."""
    t = np.loadtxt(trajectory, comments="#", ndmin=2)
    o = np.loadtxt(odometry, delimiter=",", skiprows=1, ndmin=2)
    problems = []
    if len(t) < int(min_steps):
        problems.append(f"{len(t)} estimates, expected >= {min_steps}")
    if len(t) == 0:
        return "no estimates", problems
    steps = np.linalg.norm(np.diff(t[:, 1:3], axis=0), axis=1) if len(t) > 1 else np.zeros(1)
    if steps.max() > float(max_step):
        i = int(steps.argmax())
        problems.append(f"a jump of {steps.max():.3f} m at t = {t[i + 1, 0]:.2f} s (limit {max_step})")
    odom = np.stack([np.interp(t[:, 0], o[:, 0], o[:, k]) for k in (1, 2)], axis=1)
    off = np.linalg.norm(t[:, 1:3] - odom, axis=1)
    if off.max() > float(max_off):
        problems.append(f"{off.max():.3f} m from the odometry (limit {max_off})")
    summary = (f"{len(t)} estimates, largest step {steps.max():.3f} m, "
               f"mean {off.mean():.3f} m / max {off.max():.3f} m from the odometry")
    return summary, problems


if __name__ == "__main__":
    summary, problems = check(*sys.argv[1:6])
    print(summary)
    if problems:
        sys.exit(f"{sys.argv[1]}: " + "; ".join(problems))
