"""Reads a LeRobot v3.0 dataset the way LeRobot's loader does (lerobot 0.4.4,
``lerobot/datasets``): ``load_info`` and ``load_tasks`` (pandas), ``load_episodes`` and
``load_nested_dataset`` (``datasets.Dataset.from_parquet`` over ``*/*.parquet``, filtered by
episode index), and each frame decoded by PyAV at ``from_timestamp + timestamp`` within
``tolerance_s`` of a decoded frame's pts (``decode_video_frames`` with the pyav backend).
It shares no code with ``langmp.demos``: it checks the writer from the reader's side."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import av
import datasets
import numpy as np
import pandas as pd
import pyarrow.dataset as pa_ds

TOLERANCE_S = 1e-4


@dataclass(frozen=True)
class LoadedEpisode:
    task: str
    rows: dict[str, np.ndarray]
    images: dict[str, np.ndarray]


def load_info(root: Path) -> dict[str, Any]:
    info: dict[str, Any] = json.loads((root / "meta/info.json").read_text())
    for ft in info["features"].values():
        ft["shape"] = tuple(ft["shape"])
    return info


def load_nested_dataset(folder: Path, episodes: list[int] | None = None) -> datasets.Dataset:
    paths = sorted(folder.glob("*/*.parquet"))
    assert paths, f"no parquet file in {folder}"
    filters = pa_ds.field("episode_index").isin(episodes) if episodes is not None else None
    return datasets.Dataset.from_parquet([str(p) for p in paths], filters=filters)


def decode_frames(path: Path, timestamps: list[float]) -> np.ndarray:
    loaded, pts = [], []
    with av.open(str(path)) as container:
        for frame in container.decode(video=0):
            loaded.append(frame.to_ndarray(format="rgb24"))
            pts.append(float(frame.pts * frame.time_base))
    query = np.asarray(timestamps)[:, None]
    distance = np.abs(query - np.asarray(pts)[None, :])
    closest = distance.argmin(axis=1)
    assert np.all(distance.min(axis=1) < TOLERANCE_S), (timestamps, pts)
    return np.stack([loaded[i] for i in closest])


def load_episode(root: Path, episode_index: int) -> LoadedEpisode:
    info = load_info(root)
    tasks = pd.read_parquet(root / "meta/tasks.parquet")
    episodes = load_nested_dataset(root / "meta/episodes")
    episodes = episodes.select_columns([k for k in episodes.features if not k.startswith("stats/")])
    (ep,) = [e for e in episodes if e["episode_index"] == episode_index]
    data = load_nested_dataset(root / "data", [episode_index]).with_format("numpy")
    rows = {key: np.asarray(data[key]) for key in data.column_names}
    by_index = {int(i): str(t) for t, i in zip(tasks.index, tasks["task_index"], strict=True)}
    (task_index,) = set(rows["task_index"].tolist())
    images = {}
    for key, ft in info["features"].items():
        if ft["dtype"] != "video":
            continue
        path = root / info["video_path"].format(
            video_key=key,
            chunk_index=ep[f"videos/{key}/chunk_index"],
            file_index=ep[f"videos/{key}/file_index"],
        )
        shifted = [ep[f"videos/{key}/from_timestamp"] + float(t) for t in rows["timestamp"]]
        images[key] = decode_frames(path, shifted)
    assert ep["tasks"] == [by_index[task_index]]
    assert len(rows["index"]) == ep["length"] == ep["dataset_to_index"] - ep["dataset_from_index"]
    return LoadedEpisode(by_index[task_index], rows, images)
