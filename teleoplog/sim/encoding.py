"""Camera frames to the bytes of a sensor_msgs/CompressedImage (JPEG or PNG).

JPEG needs Pillow (installed with rerun-sdk); without it frames are PNG, written with
zlib and struct from the standard library.
"""

from __future__ import annotations

import io
import struct
import zlib

import numpy as np

from teleoplog.errors import ConfigError

try:
    from PIL import Image as _PILImage
except ImportError:  # pragma: no cover - Pillow comes with rerun-sdk
    _PILImage = None


def jpeg_available() -> bool:
    """True when JPEG encoding (Pillow) is available."""
    return _PILImage is not None


def _check_frame(frame: np.ndarray) -> np.ndarray:
    frame = np.asarray(frame)
    if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
        raise ConfigError(f"a camera frame must be HxWx3 uint8, got {frame.dtype} {frame.shape}")
    return np.ascontiguousarray(frame)


def encode_png(frame: np.ndarray) -> bytes:
    """PNG bytes of an RGB frame (8-bit truecolour, no filtering), standard library only."""
    frame = _check_frame(frame)
    height, width, _ = frame.shape
    rows = np.concatenate([np.zeros((height, 1), np.uint8), frame.reshape(height, -1)], axis=1)

    def chunk(kind: bytes, payload: bytes) -> bytes:
        body = kind + payload
        return struct.pack(">I", len(payload)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(rows.tobytes(), 6)) + chunk(b"IEND", b""))


def encode_frame(
    frame: np.ndarray, image_format: str = "jpeg", quality: int = 85
) -> tuple[bytes, str]:
    """Encoded bytes and the CompressedImage ``format`` actually used ("jpeg" or "png")."""
    frame = _check_frame(frame)
    if image_format == "jpeg" and _PILImage is not None:
        buffer = io.BytesIO()
        _PILImage.fromarray(frame).save(buffer, format="JPEG", quality=quality)
        return buffer.getvalue(), "jpeg"
    if image_format not in ("jpeg", "png"):
        raise ConfigError(f"unknown image format {image_format!r} (jpeg or png)")
    return encode_png(frame), "png"


def decode_frame(data: bytes) -> np.ndarray:
    """Decode JPEG/PNG bytes to an HxWx3 uint8 array (needs Pillow)."""
    if _PILImage is None:  # pragma: no cover
        raise ConfigError("decoding images needs Pillow")
    with _PILImage.open(io.BytesIO(data)) as image:
        return np.asarray(image.convert("RGB"))
