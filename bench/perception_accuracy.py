"""Perception accuracy and speed on random simulated scenes, against simulator ground truth.

    MUJOCO_GL=egl .venv/bin/python bench/perception_accuracy.py            # 100 scenes
    MUJOCO_GL=egl .venv/bin/python bench/perception_accuracy.py --scenes 20

Each scene places 4 to 10 random objects (labels may repeat) with ``randomize_poses``, lets
them settle, and renders the front camera at 640x480. Perception runs on that frame twice,
with depth noise off and on (``DepthNoiseModel()`` defaults, seeded per scene).

What is compared with what:
- position: the estimated ``position_m`` (center of the visible points' oriented box, or of the
  circle fitted to a round object's camera-facing outline; bottom snapped to the table when
  near it) against the object's true geometric center, i.e. its body origin (footprint center
  on the table) plus half its height along its up axis;
- top height: estimated ``top_height_m`` against the true top (origin z + height), reported
  separately, upright objects only;
- yaw: only for kinds that are not round, upright, and whose footprint is not square; the true
  yaw is that of the long side (body yaw, plus 90 deg when the kind is wider than long), both
  compared modulo 180 deg; square kinds (box, cube) are compared modulo 90 deg;
- found: every object with at least 200 segmented pixels must be in the scene, matched by
  label to the nearest estimate within 5 cm;
- time: ``perceive_frame`` + ``describe_scene`` per frame (rendering excluded), on the scenes
  with 10 objects;
- manipulation (``--manipulation``, default on): scripted grasps and carries of several kinds
  beside other objects, a ball dropped into a cup, an apple in a bowl and a box on a plate. At
  each look the error of the held object, of the other objects (which the arm may hide), of the
  contained and of the stacked object against the truth, "lost" when the scene lacks it; both
  per frame (``perceive``) and as the agent sees it (``track_scene``, merged into the last look).
The sim detector reads the segmentation render only; ground truth is read by this checker alone.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import time
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from langmp.errors import InvalidInputError
from langmp.perception import (
    DepthNoiseModel,
    describe_scene,
    noisy_frame,
    perceive,
    perceive_frame,
)
from langmp.perception.memory import track_scene
from langmp.perception.scene import SceneState
from langmp.sim.camera import FRONT_CAMERA
from langmp.sim.objects import get_kind
from langmp.sim.robot import SimRobot
from langmp.sim.scene_spec import ObjectSpec, SceneSpec, randomize_poses
from langmp.sim.world import WorldConfig

KINDS = (
    "box", "cube", "chip bag", "can", "bottle", "sponge", "ball", "cup", "apple", "banana",
    "pear", "orange", "bowl", "mug", "spoon", "bread", "marker",
)  # fmt: skip
MIN_PIXELS = 200
MATCH_RADIUS_M = 0.05
FLOORS = {"median_m": 0.01, "p95_m": 0.025, "yaw_median_deg": 5.0, "ms_per_frame": 20.0}


def random_scene(rng: np.random.Generator, n_objects: int, seed: int) -> SceneSpec:
    """Random kinds (repeats allowed) at random poses; redraws kinds that do not fit."""
    for attempt in range(20):
        kinds = rng.choice(KINDS, size=n_objects, replace=True)
        objects = tuple(ObjectSpec(f"{kind} {i}", str(kind)) for i, kind in enumerate(kinds))
        try:
            return randomize_poses(SceneSpec(objects), seed=seed + attempt)
        except InvalidInputError:
            continue
    raise InvalidInputError(f"no {n_objects}-object scene fit the table in 20 draws")


def true_center_and_top(position_m: np.ndarray, up: np.ndarray, height_m: float) -> tuple:
    return position_m + up * height_m / 2, float(position_m[2] + up[2] * height_m)


def yaw_truth(spec: ObjectSpec, yaw_rad: float) -> tuple[float, float] | None:
    """(true long-side yaw, symmetry period) or None when yaw is undefined for this kind."""
    kind = get_kind(spec.kind)
    length, width, _ = spec.resolved_size_m
    if kind.round:
        return None
    if abs(length - width) < 0.1 * max(length, width):
        return yaw_rad, np.pi / 2
    return (yaw_rad + (np.pi / 2 if width > length else 0.0)), np.pi


def angle_error_deg(estimate: float, truth: float, period: float) -> float:
    diff = np.mod(estimate - truth + period / 2, period) - period / 2
    return float(np.degrees(abs(diff)))


def evaluate(frame, robot: SimRobot, scene: SceneSpec, records: dict, key: str) -> float:
    ee = robot.end_effector_state()
    start = time.perf_counter()
    result = perceive_frame(frame, ee)
    describe_scene(result.scene)
    elapsed = time.perf_counter() - start
    truth = robot.ground_truth_object_poses()
    assert frame.segmentation is not None
    counts = np.bincount(frame.segmentation.reshape(-1) + 1, minlength=len(scene.objects) + 1)
    used: set[str] = set()
    for index, spec in enumerate(scene.objects):
        pose = truth[spec.name]
        up = pose.up_axis
        height = spec.resolved_size_m[2]
        center, top = true_center_and_top(pose.position_m, up, height)
        candidates = [
            o for o in result.scene.objects if o.label == spec.resolved_label and o.name not in used
        ]
        best = min(
            candidates, key=lambda o: float(np.linalg.norm(o.position_m - center)), default=None
        )
        n_pixels = int(counts[index + 1])
        if best is None or np.linalg.norm(best.position_m[:2] - center[:2]) > MATCH_RADIUS_M:
            if n_pixels >= MIN_PIXELS:
                records[key]["lost"].append(f"{spec.kind} ({n_pixels} px)")
            continue
        used.add(best.name)
        records[key]["found_pixels"].append(n_pixels)
        error = float(np.linalg.norm(best.position_m - center))
        records[key]["position"].append(error)
        records[key]["position_xy"].append(float(np.linalg.norm(best.position_m[:2] - center[:2])))
        records[key]["by_kind"].setdefault(spec.kind, []).append(error)
        upright = up[2] > 0.95
        if upright:
            records[key]["top"].append(abs(best.top_height_m - top))
        yaw = yaw_truth(spec, pose.yaw_rad)
        if yaw is not None and upright:
            if best.yaw_rad is None:
                records[key]["yaw_missing"].append(spec.kind)
            else:
                err = angle_error_deg(best.yaw_rad, *yaw)
                records[key]["yaw"].append(err)
                records[key]["yaw_by_kind"].setdefault(spec.kind, []).append(err)
    return elapsed


def medians(by_kind: dict[str, list[float]]) -> dict[str, float]:
    return {kind: statistics.median(values) for kind, values in sorted(by_kind.items())}


def percentile(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else float("nan")


GRASPED = (
    # kind, grasp height above the table (m), gripper yaw at the grasp (rad)
    ("box", 0.025, 0.0),
    ("banana", 0.015, 0.0),
    ("sponge", 0.015, 0.0),
    ("can", 0.06, 0.0),
    ("ball", 0.02, 0.0),
    ("apple", 0.035, 0.0),
)
CARRY_TO = ((0.5, 0.0, 0.2), (0.55, 0.12, 0.12), (0.5, 0.15, 0.05))
"""Where each grasped object is carried, one look at each stop; the last stop sits over the
neighbors' side, so the arm hides them."""


class Looker:
    """Perception per frame and as the agent merges looks, with errors against the truth."""

    def __init__(self, robot: SimRobot, errors: dict[str, dict[str, list]]) -> None:
        self.robot, self.errors, self.memory = robot, errors, None

    def look(self, roles: dict[str, str]) -> None:
        """One look; ``roles`` maps spec names to the error list each belongs to."""
        observation = self.robot.observe()
        raw = perceive(observation.frames["front"], observation.end_effector)
        self.memory = track_scene(self.memory, raw)
        truth = self.robot.ground_truth_object_poses()
        for key, scene in (("per frame", raw), ("tracked", self.memory)):
            for spec in self.robot.world.scene.objects:
                role = roles.get(spec.name)
                if role is None:
                    continue
                pose = truth[spec.name]
                center, _ = true_center_and_top(
                    pose.position_m, pose.up_axis, spec.resolved_size_m[2]
                )
                error = _nearest_error(scene, spec.resolved_label, center)
                bucket = self.errors[key].setdefault(role, [])
                bucket.append(error)


def _nearest_error(scene: SceneState, label: str, center: np.ndarray) -> float:
    """3D error of the nearest object of ``label``; inf when the scene has none (lost)."""
    found = [
        float(np.linalg.norm(o.position_m - center)) for o in scene.objects if o.label == label
    ]
    return min(found, default=float("inf"))


def _grasp_and_carry(kind: str, z_m: float, yaw_rad: float, errors: dict) -> None:
    x, y = 0.45, -0.15
    scene = SceneSpec(
        (
            ObjectSpec("held", kind, (x, y)),
            ObjectSpec("neighbor 1", "bottle", (0.62, 0.05)),
            ObjectSpec("neighbor 2", "cube" if kind != "cube" else "box", (0.45, 0.25)),
        )
    )
    robot = SimRobot(scene)
    looker = Looker(robot, errors)
    roles = {
        "neighbor 1": "others during grasp and carry",
        "neighbor 2": "others during grasp and carry",
    }
    looker.look({"held": "held object", **roles})
    robot.move_to(np.array([x, y, 0.15, yaw_rad, 0.0]), 1.0)
    robot.move_to(np.array([x, y, z_m, yaw_rad, 0.0]), 1.0)
    robot.move_to(np.array([x, y, z_m, yaw_rad, 1.0]), 0.5)
    robot.hold(0.2)
    looker.look({"held": "held object", **roles})
    for stop in CARRY_TO:
        robot.move_to(np.array([*stop, yaw_rad, 1.0]), 1.0)
        looker.look({"held": "held object", **roles})
    robot.move_to(np.array([*CARRY_TO[-1], yaw_rad, 0.0]), 0.5)
    robot.hold(0.5)
    robot.move_to(np.array([0.35, 0.0, 0.4, yaw_rad, 0.0]), 1.0)
    looker.look({"held": "released object", **roles})


def _placed(robot: SimRobot, name: str, position_m: tuple[float, float, float]) -> None:
    """Bench setup only: put a free object at rest somewhere (a stack, a filled container)."""
    import mujoco

    model, data = robot.world.model, robot.world.data
    joint = model.body(name).jntadr[0]
    qpos, dof = model.jnt_qposadr[joint], model.jnt_dofadr[joint]
    data.qpos[qpos : qpos + 3] = position_m
    data.qpos[qpos + 3 : qpos + 7] = (1.0, 0.0, 0.0, 0.0)
    data.qvel[dof : dof + 6] = 0.0
    mujoco.mj_forward(model, data)
    robot.hold(0.5)


def _contained_and_stacked(errors: dict) -> None:
    robot = SimRobot(
        SceneSpec(
            (ObjectSpec("apple", "apple", (0.5, 0.1)), ObjectSpec("bowl", "bowl", (0.5, 0.1)))
        )
    )
    Looker(robot, errors).look({"apple": "in a container"})
    for x, y in ((0.5, 0.1), (0.45, -0.15), (0.6, 0.0)):
        robot = SimRobot(
            SceneSpec(
                (ObjectSpec("cube", "box", (x, y + 0.3)), ObjectSpec("plate", "plate", (x, y)))
            )
        )
        _placed(robot, "cube", (x, y, 0.016))
        Looker(robot, errors).look({"cube": "stacked on another"})
        robot = SimRobot(
            SceneSpec((ObjectSpec("top", "cube", (x, y + 0.3)), ObjectSpec("base", "box", (x, y))))
        )
        _placed(robot, "top", (x, y, 0.051))
        Looker(robot, errors).look({"top": "stacked on another"})
    ball, cup = ObjectSpec("ball", "ball", (0.45, -0.2)), ObjectSpec("cup", "cup", (0.5, 0.1))
    robot = SimRobot(SceneSpec((ball, cup)))
    looker = Looker(robot, errors)
    looker.look({})
    robot.move_to(np.array([*ball.xy_m, 0.15, 0.0, 0.0]), 1.0)
    robot.move_to(np.array([*ball.xy_m, 0.02, 0.0, 0.0]), 1.0)
    robot.move_to(np.array([*ball.xy_m, 0.02, 0.0, 1.0]), 0.5)
    robot.hold(0.2)
    robot.move_to(np.array([*ball.xy_m, 0.2, 0.0, 1.0]), 1.0)
    looker.look({})
    robot.move_to(np.array([*cup.xy_m, 0.2, 0.0, 1.0]), 1.5)
    robot.move_to(np.array([*cup.xy_m, 0.2, 0.0, 0.0]), 0.5)
    robot.hold(1.0)
    looker.look({"ball": "in a container"})


def manipulation(console: Console) -> dict:
    """The manipulation measures of the module docstring, printed and returned."""
    errors: dict[str, dict[str, list]] = {"per frame": {}, "tracked": {}}
    for kind, z_m, yaw_rad in GRASPED:
        _grasp_and_carry(kind, z_m, yaw_rad, errors)
    _contained_and_stacked(errors)
    table = Table(title="Manipulation: 3D error against the truth (cm), lost = not in the scene")
    for column in ("", "looks", "per frame median", "p95", "lost", "tracked median", "p95", "lost"):
        table.add_column(column, justify="right")
    summary: dict = {}
    for role in errors["tracked"]:
        row = [role, str(len(errors["tracked"][role]))]
        for key in ("per frame", "tracked"):
            values = errors[key][role]
            kept = [v for v in values if np.isfinite(v)]
            lost = len(values) - len(kept)
            summary.setdefault(key, {})[role] = {
                "median_m": percentile(kept, 50),
                "p95_m": percentile(kept, 95),
                "lost": lost,
                "looks": len(values),
            }
            row += [
                f"{100 * percentile(kept, 50):.2f}",
                f"{100 * percentile(kept, 95):.2f}",
                str(lost),
            ]
        table.add_row(*row)
    console.print(table)
    return summary


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--scenes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--manipulation",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="also measure held, hidden, contained and stacked objects",
    )
    parser.add_argument("--out", type=Path, default=Path("bench/results/perception_accuracy.json"))
    args = parser.parse_args()
    camera = dataclasses.replace(FRONT_CAMERA, width_px=640, height_px=480)
    config = WorldConfig(cameras=(camera,))
    rng = np.random.default_rng(args.seed)
    noise = DepthNoiseModel()
    lists = (
        "position",
        "position_xy",
        "top",
        "yaw",
        "yaw_missing",
        "lost",
        "found_pixels",
        "ms_10",
    )
    empty: dict = {**{name: [] for name in lists}, "by_kind": {}, "yaw_by_kind": {}}
    records = {
        "noise off": json.loads(json.dumps(empty)),
        "noise on": json.loads(json.dumps(empty)),
    }
    n_objects_total = 0
    for index in range(args.scenes):
        n_objects = 10 if index % 2 == 0 else int(rng.integers(4, 10))
        scene = random_scene(rng, n_objects, seed=args.seed * 100_000 + index)
        robot = SimRobot(scene, config=config)
        frame = robot.render(camera.name)
        n_objects_total += n_objects
        for key, shown in (
            ("noise off", frame),
            ("noise on", noisy_frame(frame, noise, seed=index)),
        ):
            elapsed = evaluate(shown, robot, scene, records, key)
            if n_objects == 10:
                records[key]["ms_10"].append(1000 * elapsed)
    console = Console()
    table = Table(title=f"Perception on {args.scenes} scenes, {n_objects_total} objects, 640x480")
    for column in ("", "floor", "noise off", "noise on"):
        table.add_column(column, justify="right")
    summary: dict[str, dict[str, float | int | list[str]]] = {}
    for key, rec in records.items():
        summary[key] = {
            "position_median_m": percentile(rec["position"], 50),
            "position_p95_m": percentile(rec["position"], 95),
            "position_xy_median_m": percentile(rec["position_xy"], 50),
            "position_xy_p95_m": percentile(rec["position_xy"], 95),
            "top_median_m": percentile(rec["top"], 50),
            "top_p95_m": percentile(rec["top"], 95),
            "yaw_median_deg": percentile(rec["yaw"], 50),
            "yaw_p95_deg": percentile(rec["yaw"], 95),
            "yaw_compared": len(rec["yaw"]),
            "yaw_missing": len(rec["yaw_missing"]),
            "found": len(rec["position"]),
            "lost_with_200px": rec["lost"],
            "ms_median_10_objects": percentile(rec["ms_10"], 50),
            "ms_p95_10_objects": percentile(rec["ms_10"], 95),
            "frames_10_objects": len(rec["ms_10"]),
            "position_median_by_kind_m": medians(rec["by_kind"]),
            "yaw_median_by_kind_deg": medians(rec["yaw_by_kind"]),
        }
    rows = [
        ("position median (cm)", "position_median_m", 100, "<= 1.0"),
        ("position p95 (cm)", "position_p95_m", 100, "<= 2.5"),
        ("position xy median (cm)", "position_xy_median_m", 100, ""),
        ("position xy p95 (cm)", "position_xy_p95_m", 100, ""),
        ("top height median (cm)", "top_median_m", 100, ""),
        ("top height p95 (cm)", "top_p95_m", 100, ""),
        ("yaw median (deg)", "yaw_median_deg", 1, "<= 5"),
        ("yaw p95 (deg)", "yaw_p95_deg", 1, ""),
        ("ms / frame, 10 objects, median", "ms_median_10_objects", 1, "<= 20"),
        ("ms / frame, 10 objects, p95", "ms_p95_10_objects", 1, ""),
    ]
    for title, field, scale, floor in rows:
        table.add_row(title, floor, *(f"{float(summary[k][field]) * scale:.2f}" for k in records))  # type: ignore[arg-type]
    for title, field in (("objects found", "found"), ("yaw compared", "yaw_compared"),
                         ("yaw missing (None)", "yaw_missing")):  # fmt: skip
        table.add_row(title, "", *(str(summary[k][field]) for k in records))
    table.add_row("lost with >= 200 px", "0", *(str(len(records[k]["lost"])) for k in records))
    console.print(table)
    for key in records:
        console.print(
            f"[bold]{key}[/] position median by kind (cm): "
            + ", ".join(
                f"{k} {100 * v:.1f}" for k, v in summary[key]["position_median_by_kind_m"].items()
            )
        )  # type: ignore[union-attr]
        console.print(
            f"[bold]{key}[/] yaw median by kind (deg): "
            + ", ".join(f"{k} {v:.1f}" for k, v in summary[key]["yaw_median_by_kind_deg"].items())
        )  # type: ignore[union-attr]
    verdicts = []
    for key in records:
        s = summary[key]
        ok = (
            float(s["position_median_m"]) <= FLOORS["median_m"]  # type: ignore[arg-type]
            and float(s["position_p95_m"]) <= FLOORS["p95_m"]  # type: ignore[arg-type]
            and float(s["yaw_median_deg"]) <= FLOORS["yaw_median_deg"]  # type: ignore[arg-type]
            and float(s["ms_median_10_objects"]) <= FLOORS["ms_per_frame"]  # type: ignore[arg-type]
            and not records[key]["lost"]
        )
        verdicts.append(ok)
        console.print(f"{key}: {'all floors met' if ok else 'FLOOR MISSED'}")
    if args.manipulation:
        summary["manipulation"] = manipulation(console)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"scenes": args.scenes, "summary": summary}, indent=2))
    console.print(f"wrote {args.out}")
    raise SystemExit(0 if all(verdicts) else 1)


if __name__ == "__main__":
    main()
