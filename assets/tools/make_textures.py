#!/usr/bin/env python3
"""Writes the project's procedural textures into assets/textures/ (PNG, RGBA8).

Run from the repository root: `python3 assets/tools/make_textures.py`.
Standard library only (zlib + struct), so the output is reproducible byte for byte.
"""
import math
import os
import struct
import zlib

OUT = os.path.join(os.path.dirname(__file__), "..", "textures")
# Textures only the tests use live in the tests' project (a scene names files inside
# its own project).
TEST_OUT = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "textures")


def png_bytes(width, height, pixel):
    """An RGBA8 PNG of `pixel(x, y) -> (r, g, b, a)`."""
    rows = bytearray()
    for y in range(height):
        rows.append(0)  # filter: none
        for x in range(width):
            rows.extend(pixel(x, y))

    def chunk(tag, data):
        body = tag + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n"
    png += chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(bytes(rows), 9))
    png += chunk(b"IEND", b"")
    return png


def write_png(path, width, height, pixel):
    with open(path, "wb") as f:
        f.write(png_bytes(width, height, pixel))


def hash01(x, y, seed):
    h = (x * 374761393 + y * 668265263 + seed * 982451653) & 0xFFFFFFFF
    h = ((h ^ (h >> 13)) * 1274126177) & 0xFFFFFFFF
    return (h ^ (h >> 16)) / 0xFFFFFFFF


def tiles(x, y):
    """Stone floor tiles: 4x4 tiles per texture with dark grout and per-tile tint."""
    size, grout = 64, 3
    tx, ty = x // size, y // size
    lx, ly = x % size, y % size
    if lx < grout or ly < grout:
        return (58, 54, 50, 255)
    tint = 0.85 + 0.15 * hash01(tx, ty, 1)
    grain = 0.93 + 0.07 * hash01(x, y, 2)
    base = (196, 186, 170)
    return tuple(int(c * tint * grain) for c in base) + (255,)


def plaster(x, y):
    """Warm plaster with soft low-frequency variation."""
    v = 0.9 + 0.05 * math.sin(x * 0.07) * math.sin(y * 0.05) + 0.05 * hash01(x, y, 3)
    return tuple(min(255, int(c * v)) for c in (228, 214, 190)) + (255,)


def checker(x, y):
    """Two-tone checker (8x8 squares per texture) for calibration objects."""
    on = ((x // 32) + (y // 32)) % 2 == 0
    return (235, 235, 235, 255) if on else (40, 90, 160, 255)


def checker_mono(x, y):
    """White / grey checker (8x8 squares per texture): tints emissive walls in tests."""
    on = ((x // 16) + (y // 16)) % 2 == 0
    return (255, 255, 255, 255) if on else (90, 90, 90, 255)


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    write_png(os.path.join(OUT, "floor_tiles.png"), 256, 256, tiles)
    write_png(os.path.join(OUT, "plaster.png"), 128, 128, plaster)
    write_png(os.path.join(OUT, "checker.png"), 256, 256, checker)
    os.makedirs(TEST_OUT, exist_ok=True)
    write_png(os.path.join(TEST_OUT, "checker_mono.png"), 128, 128, checker_mono)
