"""The detector seam: an RGB-D frame goes in, labeled pixel masks come out.

Every source of labels (the simulator's segmentation render, an open-vocabulary model, a VLM that
points at objects) implements ``Detector``; the rest of perception only sees ``Detection``s, so
positions always come from the same back-projection, in simulation and on a real robot.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from langmp.arrays import BoolArray
from langmp.camera import RGBDFrame
from langmp.errors import InvalidInputError


@dataclass(frozen=True)
class Detection:
    """One labeled object instance in image space.

    ``mask`` is an (H, W) boolean image of the pixels that belong to the object; it may be empty
    (the object is known but not visible). ``score`` is the detector's confidence in [0, 1].
    """

    label: str
    mask: BoolArray = field(repr=False)
    score: float = 1.0

    def __post_init__(self) -> None:
        if not self.label.strip():
            raise InvalidInputError("a detection needs a non-empty label, got an empty string")
        mask = np.asarray(self.mask)
        if mask.ndim != 2:
            raise InvalidInputError(f"a detection mask must be (H, W), got shape {mask.shape}")
        if mask.dtype != np.bool_:
            mask = mask.astype(bool)
        object.__setattr__(self, "mask", mask)
        if not (0.0 <= self.score <= 1.0):
            raise InvalidInputError(f"score must lie in [0, 1], got {self.score}")

    @property
    def n_pixels(self) -> int:
        return int(np.count_nonzero(self.mask))


@runtime_checkable
class Detector(Protocol):
    """Anything that labels and segments the objects in a frame."""

    def detect(self, frame: RGBDFrame) -> list[Detection]:
        """Return one detection per object instance, masks shaped like ``frame.depth_m``."""
        ...
