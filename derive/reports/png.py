"""PNG files whose bytes depend only on the pixels.

matplotlib writes PNG through Pillow and the system's zlib, whose compressed output
differs between zlib implementations (zlib, zlib-ng) and Pillow versions.  This encoder
is fully specified here: palette (or RGB) scanlines with filter 0, one deflate block of
the fixed Huffman code (RFC 1951, 3.2.6), whose matches are runs of the pixel to the
left or of the row above, chosen greedily.  Plots are mostly flat colour, so this stays
within a small factor of zlib's size.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

# length 3..258 -> (symbol 257..285, extra bits, base), RFC 1951 3.2.5
_LENGTH_BASES = [3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115,
                 131, 163, 195, 227, 258]
_LENGTH_EXTRA = [0] * 8 + [1] * 4 + [2] * 4 + [3] * 4 + [4] * 4 + [5] * 4 + [0]
_DIST_BASES = [1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385, 513, 769, 1025, 1537,
               2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577]
_DIST_EXTRA = [0, 0, 0, 0] + [k for k in range(1, 14) for _ in range(2)]
MAX_DISTANCE = 32768


def _reversed(code: int, bits: int) -> int:
    """Huffman codes are sent most significant bit first into a stream read from the low bit."""
    return int(format(code, f"0{bits}b")[::-1], 2)


def _fixed_code(symbol: int) -> tuple[int, int]:
    """(code, bits) of a literal/length symbol in the fixed Huffman code."""
    if symbol < 144:
        return _reversed(0x30 + symbol, 8), 8
    if symbol < 256:
        return _reversed(0x190 + symbol - 144, 9), 9
    if symbol < 280:
        return _reversed(symbol - 256, 7), 7
    return _reversed(0xC0 + symbol - 280, 8), 8


_LITERAL = [_fixed_code(v) for v in range(256)]
_END = _fixed_code(256)


def _length_code(length: int) -> tuple[int, int]:
    k = max(i for i, base in enumerate(_LENGTH_BASES) if base <= length)
    code, bits = _fixed_code(257 + k)
    return code | (length - _LENGTH_BASES[k]) << bits, bits + _LENGTH_EXTRA[k]


_LENGTH = {n: _length_code(n) for n in range(3, 259)}


def _distance_code(distance: int) -> tuple[int, int]:
    k = max(i for i, base in enumerate(_DIST_BASES) if base <= distance)
    return _reversed(k, 5) | (distance - _DIST_BASES[k]) << 5, 5 + _DIST_EXTRA[k]


class _Bits:
    """Deflate's bit stream: values packed from the least significant bit."""

    def __init__(self):
        self.out = bytearray()
        self.acc = 0
        self.n = 0

    def put(self, value: int, bits: int) -> None:
        self.acc |= value << self.n
        self.n += bits
        if self.n >= 32:
            self.out += (self.acc & 0xFFFFFFFF).to_bytes(4, "little")
            self.acc >>= 32
            self.n -= 32

    def bytes(self) -> bytes:
        return bytes(self.out) + self.acc.to_bytes((self.n + 7) // 8, "little")


def _run_lengths(same: np.ndarray) -> np.ndarray:
    """For each position, how many positions from it on are True in a row (0 where False)."""
    n = same.shape[0]
    idx = np.arange(n)
    false_at = np.where(~same, idx, n)
    next_false = np.minimum.accumulate(false_at[::-1])[::-1]
    return np.where(same, next_false - idx, 0)


def deflate_rows(rows: np.ndarray) -> bytes:
    """A zlib stream of the scanlines ``rows`` (h x w x bpp uint8), each led by filter byte 0."""
    h, w, bpp = rows.shape
    stride = 1 + w * bpp
    if stride > MAX_DISTANCE:
        raise ValueError(f"rows of {w} pixels are too wide for this encoder")
    bits = _Bits()
    bits.put(0b011, 3)  # final block, fixed Huffman code
    distances: dict[int, tuple[int, int]] = {}

    def match(distance: int, length: int) -> None:
        dcode = distances.get(distance) or distances.setdefault(distance, _distance_code(distance))
        while length:
            k = 258 if length >= 261 or length == 258 else (length if length <= 258 else length - 3)
            code, n = _LENGTH[k]
            bits.put(code, n)
            bits.put(*dcode)
            length -= k

    pixels = rows.reshape(h, w, bpp)
    left = np.zeros((h, w), dtype=bool)
    left[:, 1:] = np.all(pixels[:, 1:] == pixels[:, :-1], axis=2)
    above = np.zeros((h, w), dtype=bool)
    above[1:] = np.all(pixels[1:] == pixels[:-1], axis=2)
    left_run = _run_lengths(left.ravel()).reshape(h, w)
    above_run = _run_lengths(above.ravel()).reshape(h, w)
    for r in range(h):
        bits.put(*_LITERAL[0])  # filter type 0
        row, lr, ar = pixels[r].tobytes(), left_run[r], above_run[r]
        i = 0
        while i < w:
            a = min(int(ar[i]), w - i)
            b = min(int(lr[i]), w - i)
            if a * bpp >= 3 and a >= b:
                match(stride, a * bpp)
                i += a
            elif b * bpp >= 3:
                match(bpp, b * bpp)
                i += b
            else:
                for byte in row[i * bpp:(i + 1) * bpp]:
                    bits.put(*_LITERAL[byte])
                i += 1
    bits.put(*_END)
    raw = b"".join(b"\0" + pixels[r].tobytes() for r in range(h))
    return b"\x78\x01" + bits.bytes() + struct.pack(">I", zlib.adler32(raw))


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def encode(rgba: np.ndarray) -> bytes:
    """PNG of an h x w x 4 uint8 image: palette if it has at most 256 colours, else RGB(A).

    Palette order: most frequent colour first, ties by colour value (deterministic).
    """
    rgba = np.ascontiguousarray(rgba, dtype=np.uint8)
    h, w, _ = rgba.shape
    opaque = bool(np.all(rgba[:, :, 3] == 255))
    image = rgba[:, :, :3] if opaque else rgba
    channels = image.shape[2]
    packed = np.zeros((h, w), dtype=np.uint32)
    for c in range(channels):
        packed = packed << 8 | image[:, :, c].astype(np.uint32)
    colours, inverse, counts = np.unique(packed.ravel(), return_inverse=True, return_counts=True)
    header = struct.pack(">IIBBBBB", w, h, 8, 3 if len(colours) <= 256 else (2 if opaque else 6), 0, 0, 0)
    chunks = [_chunk(b"IHDR", header)]
    if len(colours) <= 256:
        order = np.lexsort((colours, -counts))  # by count descending, then colour
        index = np.empty(len(colours), dtype=np.uint8)
        index[order] = np.arange(len(colours), dtype=np.uint8)
        table = [[int(colours[k]) >> 8 * (channels - 1 - c) & 0xFF for c in range(channels)] for k in order]
        chunks.append(_chunk(b"PLTE", bytes(v for colour in table for v in colour[:3])))
        if not opaque:
            chunks.append(_chunk(b"tRNS", bytes(colour[3] for colour in table)))
        rows = index[inverse.reshape(h, w)][:, :, None]
    else:
        rows = image
    chunks.append(_chunk(b"IDAT", deflate_rows(rows)))
    chunks.append(_chunk(b"IEND", b""))
    return b"\x89PNG\r\n\x1a\n" + b"".join(chunks)
