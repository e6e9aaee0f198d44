"""A writer of LeRobot's v3.0 dataset layout, with the libraries LeRobot's own loader reads it by.

LeRobot itself cannot be installed beside this project's pins (its releases for Python 3.11 cap
torch, huggingface-hub, packaging and av below ours; its dataset module imports torchvision,
whose reachable Linux wheels are CUDA builds that do not load against our CPU torch), so this
module writes the files ``LeRobotDataset.create`` / ``save_episode`` write (lerobot 0.4.4,
``lerobot/datasets/{lerobot_dataset,utils,compute_stats,video_utils}.py``):

    meta/info.json                      codebase_version v3.0, fps, features, totals, paths
    meta/stats.json                     per feature: min, max, mean, std, count, q01..q99
    meta/tasks.parquet                  task string (index) -> task_index
    meta/episodes/chunk-CCC/file-FFF.parquet   one row per episode: lengths, file indices,
                                        video timestamps, stats/...
    data/chunk-CCC/file-FFF.parquet     one row per frame (``datasets`` features in the schema)
    videos/KEY/chunk-CCC/file-FFF.mp4   AV1 (libsvtav1, yuv420p, g=2, crf=30) by PyAV

Each episode gets its own data, video and episode-metadata file (LeRobot starts a new file
when a size cap is reached; its loader follows each episode's file indices), so an episode is
appended by adding files, and a resumed writer never rewrites a finished one. Quantiles are
exact per episode (LeRobot approximates them by histograms) and averaged over episodes by
frame count, as LeRobot's ``aggregate_stats`` does.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from langmp.demos.frames import ACTION_NAMES, STATE_NAMES, EpisodeFrames
from langmp.errors import InvalidInputError, MissingExtraError

try:
    import av
    import datasets
    import pandas as pd
    import pyarrow as pa
    import pyarrow.parquet as pq
except ImportError as exc:  # pragma: no cover - the dev install has them
    raise MissingExtraError(
        "LeRobot datasets need datasets, pyarrow and PyAV: pip install 'langmp[demos]'"
    ) from exc

CODEBASE_VERSION: Final = "v3.0"
CHUNKS_SIZE: Final = 1000
DATA_FILES_SIZE_MB: Final = 100
VIDEO_FILES_SIZE_MB: Final = 200
INFO_PATH: Final = "meta/info.json"
STATS_PATH: Final = "meta/stats.json"
TASKS_PATH: Final = "meta/tasks.parquet"
EPISODES_PATH: Final = "meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
DATA_PATH: Final = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
VIDEO_PATH: Final = "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
QUANTILES: Final = (0.01, 0.10, 0.50, 0.90, 0.99)
VIDEO_CODEC: Final = "libsvtav1"
VIDEO_OPTIONS: Final = {"g": "2", "crf": "30", "preset": "12"}
"""LeRobot's ``encode_video_frames`` defaults (``_get_codec_options`` for libsvtav1)."""
STATE_KEY: Final = "observation.state"
ACTION_KEY: Final = "action"
INDEX_KEYS: Final = ("timestamp", "frame_index", "episode_index", "index", "task_index")
TIMESTAMP_TOLERANCE_S: Final = 1e-4


def image_key(camera: str) -> str:
    return f"observation.images.{camera}"


def features_for(frames: EpisodeFrames) -> dict[str, dict[str, Any]]:
    """LeRobot's feature dictionary (``info.json`` ``features``) for episodes like ``frames``;
    the video's ``info`` is added once its first file exists."""
    height, width = frames.images.shape[1:3]
    return {
        image_key(frames.camera): {
            "dtype": "video",
            "shape": [int(height), int(width), 3],
            "names": ["height", "width", "channels"],
        },
        STATE_KEY: {"dtype": "float32", "shape": [len(STATE_NAMES)], "names": list(STATE_NAMES)},
        ACTION_KEY: {"dtype": "float32", "shape": [len(ACTION_NAMES)], "names": list(ACTION_NAMES)},
        "timestamp": {"dtype": "float32", "shape": [1], "names": None},
        "frame_index": {"dtype": "int64", "shape": [1], "names": None},
        "episode_index": {"dtype": "int64", "shape": [1], "names": None},
        "index": {"dtype": "int64", "shape": [1], "names": None},
        "task_index": {"dtype": "int64", "shape": [1], "names": None},
    }


def hf_features(features: dict[str, dict[str, Any]]) -> datasets.Features:
    """``get_hf_features_from_features``: the ``datasets`` schema of the data files."""
    out: dict[str, Any] = {}
    for key, ft in features.items():
        if ft["dtype"] == "video":
            continue
        if list(ft["shape"]) == [1]:
            out[key] = datasets.Value(dtype=ft["dtype"])
        else:
            out[key] = datasets.Sequence(
                length=ft["shape"][0], feature=datasets.Value(dtype=ft["dtype"])
            )
    return datasets.Features(out)


def feature_stats(values: NDArray[Any], axis: int | tuple[int, ...]) -> dict[str, NDArray[Any]]:
    """min, max, mean, std, count and the quantiles over ``axis`` (LeRobot's stat names)."""
    data = np.asarray(values, dtype=np.float64)
    keep = axis != 0
    stats = {
        "min": np.min(data, axis=axis, keepdims=keep),
        "max": np.max(data, axis=axis, keepdims=keep),
        "mean": np.mean(data, axis=axis, keepdims=keep),
        "std": np.std(data, axis=axis, keepdims=keep),
        "count": np.array([len(data)]),
    }
    for q in QUANTILES:
        stats[f"q{round(q * 100):02d}"] = np.quantile(data, q, axis=axis, keepdims=keep)
    if keep:  # images: (1, 3, 1, 1) -> (3, 1, 1)
        stats = {k: v if k == "count" else v[0] for k, v in stats.items()}
    return stats


def episode_stats(
    columns: dict[str, NDArray[Any]], images: dict[str, NDArray[np.uint8]]
) -> dict[str, dict[str, NDArray[Any]]]:
    """``compute_episode_stats``: vectors per component, images per channel in [0, 1]."""
    stats = {key: feature_stats(np.asarray(v).reshape(len(v), -1), 0) for key, v in columns.items()}
    for key, frames in images.items():
        channels_first = np.moveaxis(frames, 3, 1).astype(np.float64) / 255.0
        stats[key] = feature_stats(channels_first, (0, 2, 3))
    return stats


def aggregate_stats(
    per_episode: list[dict[str, dict[str, NDArray[Any]]]],
) -> dict[str, dict[str, NDArray[Any]]]:
    """``aggregate_stats``: min of mins, max of maxes, count-weighted means and quantiles, the
    pooled standard deviation."""
    out: dict[str, dict[str, NDArray[Any]]] = {}
    for key in per_episode[0]:
        parts = [e[key] for e in per_episode]
        counts = np.array([float(p["count"][0]) for p in parts])
        w = (counts / counts.sum()).reshape(-1, *([1] * np.ndim(parts[0]["mean"])))
        stacked = {name: np.array([p[name] for p in parts], dtype=np.float64) for name in parts[0]}
        mean = np.sum(w * stacked["mean"], axis=0)
        variance = np.sum(w * (stacked["std"] ** 2 + (stacked["mean"] - mean) ** 2), axis=0)
        out[key] = {
            "min": stacked["min"].min(axis=0),
            "max": stacked["max"].max(axis=0),
            "mean": mean,
            "std": np.sqrt(variance),
            "count": np.array([int(counts.sum())]),
        } | {name: np.sum(w * v, axis=0) for name, v in stacked.items() if name.startswith("q")}
    return out


def _jsonable_stats(stats: dict[str, dict[str, NDArray[Any]]]) -> dict[str, dict[str, Any]]:
    return {k: {name: np.asarray(v).tolist() for name, v in s.items()} for k, s in stats.items()}


def _write_atomically(path: Path, write: Any) -> None:
    """``write(partial_path)`` then rename: a reader sees a whole file or none."""
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f".{path.stem}.partial{path.suffix}")
    write(partial)
    os.replace(partial, path)


@contextmanager
def _scheduling_kept() -> Iterator[None]:
    """Restore the calling thread's scheduling policy: SVT-AV1 raises it to SCHED_FIFO 99 when it
    may (as root), and every process started afterwards inherits that, busy-waiting BLAS
    threads then starve the machine."""
    if not hasattr(os, "sched_getscheduler"):
        yield
        return
    policy, param = os.sched_getscheduler(0), os.sched_getparam(0)
    try:
        yield
    finally:
        if (os.sched_getscheduler(0), os.sched_getparam(0)) != (policy, param):
            os.sched_setscheduler(0, policy, param)


def encode_video(frames: NDArray[np.uint8], path: Path, fps: int) -> None:
    """LeRobot's ``encode_video_frames`` through PyAV, from arrays instead of PNG files."""

    os.environ.setdefault("SVT_LOG", "1")  # SVT-AV1 prints its banner on stderr otherwise

    def write(partial: Path) -> None:
        with av.open(str(partial), "w") as output:
            stream = output.add_stream(VIDEO_CODEC, fps, options=dict(VIDEO_OPTIONS))
            stream.pix_fmt = "yuv420p"
            stream.height, stream.width = frames.shape[1:3]
            for rgb in frames:
                output.mux(stream.encode(av.VideoFrame.from_ndarray(rgb, format="rgb24")))
            output.mux(stream.encode())

    with _scheduling_kept():
        _write_atomically(path, write)


def video_info(path: Path) -> dict[str, Any]:
    """``get_video_info`` (and ``get_audio_info``'s ``has_audio``) of an encoded file."""
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        return {
            "video.height": stream.height,
            "video.width": stream.width,
            "video.codec": stream.codec.canonical_name,
            "video.pix_fmt": stream.pix_fmt,
            "video.is_depth_map": False,
            "video.fps": int(stream.base_rate or 0),
            "video.channels": 3,
            "has_audio": len(container.streams.audio) > 0,
        }


def video_duration_s(path: Path) -> float:
    """``get_video_duration_in_s``."""
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        if stream.duration is not None and stream.time_base is not None:
            return float(stream.duration * stream.time_base)
        if container.duration is None:
            raise InvalidInputError(f"{path}: the video states no duration")
        return float(container.duration / av.time_base)


@dataclass(frozen=True)
class EpisodeWritten:
    """Where an episode went: its index, its first global frame index and its frame count."""

    episode_index: int
    dataset_from_index: int
    length: int
    task_index: int


class LeRobotWriter:
    """Appends episodes to a v3.0 dataset at ``root``; ``open`` continues an existing one."""

    def __init__(self, root: Path, fps: int, robot_type: str) -> None:
        self.root = Path(root)
        self.fps = fps
        self.robot_type = robot_type
        self.features: dict[str, dict[str, Any]] | None = None
        self.tasks: dict[str, int] = {}
        self.episodes: list[dict[str, Any]] = []
        self._stats: list[dict[str, dict[str, NDArray[Any]]]] = []

    @classmethod
    def open(cls, root: Path) -> LeRobotWriter:
        """The writer of the dataset at ``root``, its episodes as their metadata files say."""
        info = json.loads((root / INFO_PATH).read_text("utf-8"))
        if info.get("codebase_version") != CODEBASE_VERSION:
            raise InvalidInputError(
                f"{root} holds a LeRobot {info.get('codebase_version')} dataset; this writer "
                f"appends to {CODEBASE_VERSION} only"
            )
        writer = cls(root, int(info["fps"]), str(info["robot_type"]))
        writer.features = info["features"] if info["total_episodes"] else None
        if (root / TASKS_PATH).is_file():
            tasks = pd.read_parquet(root / TASKS_PATH)
            writer.tasks = {
                str(t): int(i) for t, i in zip(tasks.index, tasks["task_index"], strict=True)
            }
        paths = sorted((root / "meta/episodes").glob("*/*.parquet"))
        rows = [r for p in paths for r in pq.read_table(p).to_pylist()]
        writer.episodes = sorted(rows, key=lambda r: int(r["episode_index"]))
        if [r["episode_index"] for r in writer.episodes] != list(range(len(writer.episodes))):
            raise InvalidInputError(f"{root}: the episode metadata files skip an episode index")
        writer.episodes = writer.episodes[: info["total_episodes"]]
        writer._stats = [_stats_of(r) for r in writer.episodes]
        return writer

    @property
    def total_frames(self) -> int:
        return int(self.episodes[-1]["dataset_to_index"]) if self.episodes else 0

    def add_episode(self, frames: EpisodeFrames, task: str) -> EpisodeWritten:
        """Write ``frames`` as the next episode, ``task`` its instruction."""
        if frames.fps != self.fps:
            raise InvalidInputError(f"episode at {frames.fps} fps; the dataset is {self.fps} fps")
        expected_s = np.arange(len(frames)) / self.fps
        if np.max(np.abs(frames.times_s - expected_s)) > 0.5 / self.fps:
            raise InvalidInputError("episode frames are not 1/fps s apart")
        features = features_for(frames)
        if self.features is not None and _shapes(self.features) != _shapes(features):
            raise InvalidInputError(
                f"episode features {_shapes(features)} differ from the dataset's "
                f"{_shapes(self.features)}"
            )
        episode = len(self.episodes)
        chunk, file = divmod(episode, CHUNKS_SIZE)
        at = {"chunk_index": chunk, "file_index": file}
        if task not in self.tasks:
            self.tasks[task] = len(self.tasks)
            order = sorted(self.tasks, key=self.tasks.__getitem__)
            table = pd.DataFrame({"task_index": [self.tasks[t] for t in order]}, index=order)
            _write_atomically(self.root / TASKS_PATH, table.to_parquet)
        n, start = len(frames), self.total_frames
        columns: dict[str, NDArray[Any]] = {
            STATE_KEY: frames.states.astype(np.float32),
            ACTION_KEY: frames.actions.astype(np.float32),
            "timestamp": expected_s.astype(np.float32),
            "frame_index": np.arange(n, dtype=np.int64),
            "episode_index": np.full(n, episode, dtype=np.int64),
            "index": np.arange(start, start + n, dtype=np.int64),
            "task_index": np.full(n, self.tasks[task], dtype=np.int64),
        }
        schema = hf_features(features)
        dataset = datasets.Dataset.from_dict(
            {k: list(v) for k, v in columns.items()}, features=schema, split="train"
        )
        table = dataset.with_format("arrow")[:]

        def write_data(partial: Path) -> None:
            with pq.ParquetWriter(
                partial, schema=table.schema, compression="snappy", use_dictionary=True
            ) as parquet:
                parquet.write_table(table)

        _write_atomically(self.root / DATA_PATH.format(**at), write_data)
        key = image_key(frames.camera)
        video = self.root / VIDEO_PATH.format(video_key=key, **at)
        encode_video(frames.images, video, self.fps)
        if self.features is None:
            features[key]["info"] = video_info(video)
        stats = episode_stats(columns, {key: frames.images})
        row: dict[str, Any] = {
            "episode_index": episode,
            "tasks": [task],
            "length": n,
            "data/chunk_index": chunk,
            "data/file_index": file,
            "dataset_from_index": start,
            "dataset_to_index": start + n,
            f"videos/{key}/chunk_index": chunk,
            f"videos/{key}/file_index": file,
            f"videos/{key}/from_timestamp": 0.0,
            f"videos/{key}/to_timestamp": video_duration_s(video),
        }
        for feature, values in stats.items():
            for name, value in values.items():
                row[f"stats/{feature}/{name}"] = np.asarray(value).tolist()
        row["meta/episodes/chunk_index"] = chunk
        row["meta/episodes/file_index"] = file
        meta = pa.Table.from_pylist([row])
        _write_atomically(
            self.root / EPISODES_PATH.format(**at),
            lambda p: pq.write_table(meta, p, compression="snappy", use_dictionary=True),
        )
        self.episodes.append(row)
        self._stats.append(stats)
        if self.features is None:
            self.features = features
        self._write_info()
        return EpisodeWritten(episode, start, n, self.tasks[task])

    def _write_info(self) -> None:
        info = {
            "codebase_version": CODEBASE_VERSION,
            "robot_type": self.robot_type,
            "total_episodes": len(self.episodes),
            "total_frames": self.total_frames,
            "total_tasks": len(self.tasks),
            "chunks_size": CHUNKS_SIZE,
            "data_files_size_in_mb": DATA_FILES_SIZE_MB,
            "video_files_size_in_mb": VIDEO_FILES_SIZE_MB,
            "fps": self.fps,
            "splits": {"train": f"0:{len(self.episodes)}"} if self.episodes else {},
            "data_path": DATA_PATH,
            "video_path": VIDEO_PATH,
            "features": self.features or {},
        }
        stats = _jsonable_stats(aggregate_stats(self._stats)) if self._stats else {}
        for path, value in ((STATS_PATH, stats), (INFO_PATH, info)):
            text = json.dumps(value, indent=4, ensure_ascii=False)
            _write_atomically(self.root / path, lambda p, t=text: p.write_text(t, "utf-8"))

    def create(self) -> None:
        """Start an empty dataset (``info.json`` with no episodes yet)."""
        self.root.mkdir(parents=True, exist_ok=True)
        self._write_info()


def _shapes(features: dict[str, dict[str, Any]]) -> dict[str, tuple[int, ...]]:
    return {k: tuple(v["shape"]) for k, v in features.items()}


def _stats_of(row: dict[str, Any]) -> dict[str, dict[str, NDArray[Any]]]:
    stats: dict[str, dict[str, NDArray[Any]]] = {}
    for column, value in row.items():
        if column.startswith("stats/"):
            feature, name = column.removeprefix("stats/").rsplit("/", 1)
            stats.setdefault(feature, {})[name] = np.asarray(value)
    return stats


def remove_dataset(root: Path) -> None:
    """``--overwrite``: the old dataset goes before the new one starts."""
    if root.exists():
        shutil.rmtree(root)
