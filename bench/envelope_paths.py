"""The envelope on the path the robot tracks: random DMP rollouts through the workspace's
limits, clamped, then sampled at the 500 Hz ``SimRobot`` tracks. Reports how many clamped
paths still leave the floor between samples (floor: 0), by how much, and how much slower
clamping makes them (duration ratio).

Run: ``.venv/bin/python bench/envelope_paths.py``.
"""

from __future__ import annotations

import json
import sys

import numpy as np

from langmp.dmp import CartesianDMP, DMPParameters, cartesian_rollout
from langmp.safety import check_trajectory, clamp_trajectory
from langmp.sim.assets.panda import PANDA_TABLETOP_ENVELOPE
from langmp.sim.reference import sample_at

N_ROLLOUTS = 3000


def main() -> int:
    rng = np.random.default_rng(0)
    dmp = CartesianDMP()
    envelope = PANDA_TABLETOP_ENVELOPE
    clamped = still_outside = dipped = 0
    worst_dip_m = 0.0
    stretch = []
    for _ in range(N_ROLLOUTS):
        weights = rng.uniform(-1, 1, (5, dmp.n_basis)) * np.array(dmp.weight_bounds)[:, None]
        start = np.array([*rng.uniform((0.3, -0.4, 0.02), (0.7, 0.4, 0.4)), 0.0, 0.0])
        start[3] = rng.uniform(-1, 1)
        goal = np.array([*rng.uniform((0.2, -0.5, -0.05), (0.8, 0.5, 0.3)), rng.uniform(-3, 3)])
        parameters = DMPParameters(weights, goal, rng.uniform(1, 6))
        rollout = cartesian_rollout(parameters, start, dmp, dt_s=0.01)
        result, report = clamp_trajectory(rollout, envelope)
        if report.ok:
            continue
        clamped += 1
        still_outside += not check_trajectory(result, envelope).ok
        tracked = sample_at(result, np.arange(result.times_s[0], result.times_s[-1], 0.002))
        dip = envelope.floor_m - float(tracked[:, 2].min())
        if dip > 1e-9:
            dipped += 1
            worst_dip_m = max(worst_dip_m, dip)
        stretch.append(result.duration_s / rollout.duration_s)
    print(
        json.dumps(
            {
                "rollouts": N_ROLLOUTS,
                "clamped": clamped,
                "clamped still outside (check)": still_outside,
                "clamped dipping under the floor at 500 Hz": dipped,
                "worst dip (mm)": round(worst_dip_m * 1e3, 3),
                "duration ratio median": round(float(np.median(stretch)), 2),
                "duration ratio max": round(float(np.max(stretch)), 2),
            },
            indent=2,
        )
    )
    return 1 if dipped or still_outside else 0


if __name__ == "__main__":
    sys.exit(main())
