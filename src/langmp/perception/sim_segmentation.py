"""The default detector: labels and masks from the simulator's segmentation render.

It reads only ``frame.segmentation`` (an object id per pixel) and ``frame.segmentation_labels``
(the scene spec's label per id), never ground-truth poses, so every position downstream comes
from back-projecting depth exactly as on a real robot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from langmp.camera import RGBDFrame
from langmp.errors import InvalidInputError
from langmp.perception.detector import Detection


@dataclass(frozen=True)
class SimSegmentationDetector:
    """One detection per label id, in id order.

    With ``include_invisible`` (the default) ids that cover no pixel still yield an empty mask, so
    the pipeline can report "not visible" instead of silently dropping a known object.
    """

    include_invisible: bool = True

    def detect(self, frame: RGBDFrame) -> list[Detection]:
        if frame.segmentation is None:
            raise InvalidInputError(
                "SimSegmentationDetector needs frame.segmentation (a simulator render with "
                "segmentation); for a real camera use an open-vocabulary detector instead"
            )
        segmentation = frame.segmentation
        labels = frame.segmentation_labels
        n_labels = len(labels)
        low, high = int(segmentation.min()), int(segmentation.max())
        if low < -1 or high >= n_labels:
            bad = np.unique(segmentation[(segmentation < -1) | (segmentation >= n_labels)])
            raise InvalidInputError(
                f"segmentation holds ids {bad.tolist()} but segmentation_labels has only "
                f"{n_labels} entries (valid ids: -1 for background, 0..{n_labels - 1})"
            )
        counts = np.bincount(segmentation.reshape(-1) + 1, minlength=n_labels + 1)
        present_ids = {i for i in range(n_labels) if counts[i + 1] > 0}
        detections: list[Detection] = []
        for object_id, label in enumerate(labels):
            if object_id in present_ids:
                detections.append(Detection(label=label, mask=segmentation == object_id))
            elif self.include_invisible:
                detections.append(
                    Detection(label=label, mask=np.zeros(segmentation.shape, dtype=bool))
                )
        return detections
