"""Whether a light (the desk's LED, its bulb) is lit, from its pixels in the camera image: a lit
lamp is bright and strongly coloured (CALVIN's LED glows green, its bulb yellow), an unlit one
dark or grey. The scene description says which, so a policy reads it as it reads positions.
"""

from __future__ import annotations

from typing import Final

import numpy as np
from numpy.typing import NDArray

LIGHT_LABELS: Final = frozenset({"led", "light bulb"})
LIT_MIN_BRIGHTNESS: Final = 0.5
"""Least brightest channel (0..1) of a lit lamp's median pixel."""
LIT_MIN_CHROMA: Final = 0.4
"""Least spread between its brightest and darkest channel: lit lamps are saturated colours."""


def is_lit(rgb: NDArray[np.uint8], mask: NDArray[np.bool_]) -> bool | None:
    """Whether the lamp under ``mask`` looks lit in ``rgb`` (H, W, 3); None with no pixels."""
    pixels = rgb[mask].astype(np.float64) / 255.0
    if not len(pixels):
        return None
    median = np.median(pixels, axis=0)
    return bool(median.max() >= LIT_MIN_BRIGHTNESS and np.ptp(median) >= LIT_MIN_CHROMA)
