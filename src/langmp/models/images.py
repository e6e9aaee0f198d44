"""Images to attachment bytes: PNG (lossless) or JPEG, longest side capped.

Camera frames arrive as uint8 arrays (H, W, 3). Encoded bytes that already fit the cap and the
chosen format are passed through untouched, so a PNG a caller made is the PNG the model gets.
"""

from __future__ import annotations

import hashlib
import io
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from langmp.errors import InvalidInputError
from langmp.models.base import EncodedImage

ImageFormat = Literal["png", "jpeg"]
_MIME: dict[str, str] = {"png": "image/png", "jpeg": "image/jpeg"}
_PIL_FORMAT_TO_OURS: dict[str, str] = {"PNG": "png", "JPEG": "jpeg"}


@dataclass(frozen=True)
class ImageOptions:
    """How images are sent. ``max_side_px`` caps the longest side (aspect ratio kept)."""

    format: ImageFormat = "png"
    max_side_px: int = 1024
    jpeg_quality: int = 90

    def __post_init__(self) -> None:
        if self.format not in _MIME:
            raise InvalidInputError(f"image format {self.format!r}; expected 'png' or 'jpeg'")
        if self.max_side_px < 8:
            raise InvalidInputError(f"max_side_px={self.max_side_px}; must be >= 8")
        if not 1 <= self.jpeg_quality <= 95:
            raise InvalidInputError(f"jpeg_quality={self.jpeg_quality}; must be in [1, 95]")


def capped_size(width_px: int, height_px: int, max_side_px: int) -> tuple[int, int]:
    """Size after scaling so the longest side is at most ``max_side_px`` (never upscales)."""
    longest = max(width_px, height_px)
    if longest <= max_side_px:
        return width_px, height_px
    scale = max_side_px / longest
    return max(1, round(width_px * scale)), max(1, round(height_px * scale))


def encode_image(image: NDArray[np.uint8] | bytes, options: ImageOptions) -> EncodedImage:
    """Encode pixels or re-use file bytes, resizing to the cap."""
    if isinstance(image, bytes | bytearray):
        return _encode_bytes(bytes(image), options)
    return _encode_pixels(_checked_pixels(image), options)


def _checked_pixels(image: object) -> NDArray[np.uint8]:
    if not isinstance(image, np.ndarray):
        raise InvalidInputError(
            f"image is a {type(image).__name__}; expected a uint8 array (H, W, 3) or PNG/JPEG bytes"
        )
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
        raise InvalidInputError(
            f"image has dtype {image.dtype} and shape {image.shape}; expected uint8 (H, W, 3) RGB"
        )
    if image.shape[0] < 1 or image.shape[1] < 1:
        raise InvalidInputError(f"image shape {image.shape} is empty")
    return np.ascontiguousarray(image)


def _encode_bytes(data: bytes, options: ImageOptions) -> EncodedImage:
    try:
        with Image.open(io.BytesIO(data)) as opened:
            source_format = _PIL_FORMAT_TO_OURS.get(opened.format or "")
            width, height = opened.size
            if source_format == options.format and max(width, height) <= options.max_side_px:
                return _wrap(data, options.format, width, height)
            pixels = np.asarray(opened.convert("RGB"), dtype=np.uint8)
    except OSError as exc:
        raise InvalidInputError(
            f"image bytes ({len(data)} bytes) are not a readable image: {exc}"
        ) from exc
    return _encode_pixels(pixels, options)


def _encode_pixels(pixels: NDArray[np.uint8], options: ImageOptions) -> EncodedImage:
    height, width = pixels.shape[:2]
    picture = Image.fromarray(pixels)
    new_size = capped_size(width, height, options.max_side_px)
    if new_size != (width, height):
        picture = picture.resize(new_size, Image.Resampling.LANCZOS)
    buffer = io.BytesIO()
    if options.format == "png":
        picture.save(buffer, format="PNG", optimize=False, compress_level=6)
    else:
        picture.save(buffer, format="JPEG", quality=options.jpeg_quality)
    return _wrap(buffer.getvalue(), options.format, new_size[0], new_size[1])


def _wrap(data: bytes, fmt: str, width_px: int, height_px: int) -> EncodedImage:
    return EncodedImage(
        data=data,
        mime_type=_MIME[fmt],
        width_px=width_px,
        height_px=height_px,
        sha256=hashlib.sha256(data).hexdigest(),
    )


def decode_image(data: bytes) -> NDArray[np.uint8]:
    """Pixels (H, W, 3) of PNG/JPEG bytes; used by tests and the manual provider's viewers."""
    with Image.open(io.BytesIO(data)) as opened:
        return np.asarray(opened.convert("RGB"), dtype=np.uint8)
