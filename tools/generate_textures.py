#!/usr/bin/env python3
"""Writes the image textures of configs/textures/ (128 x 128 RGB PNG, seamless where the pattern
allows): wood, stone, fabric, tiles and other surfaces a tabletop scene shows, made from value
noise with fixed seeds, so they are the project's own (no licence to record) and the same on every
run. Run from the repository root; needs numpy. Usage: generate_textures.py [OUT_DIR]"""
import os
import struct
import sys
import zlib

import numpy as np

N = 128


def write_png(path, rgb):
    """rgb: (H, W, 3) uint8. A PNG writer in a dozen lines (zlib and struct only)."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def value_noise(rng, cells):
    """Tileable value noise in [0, 1]: a random lattice of `cells` x `cells`, smoothly interpolated."""
    lattice = rng.random((cells, cells))
    t = np.arange(N) * cells / N
    i = np.floor(t).astype(int)
    f = t - i
    f = f * f * (3 - 2 * f)
    i0, i1 = i % cells, (i + 1) % cells
    a = lattice[np.ix_(i0, i0)] * (1 - f)[None, :] + lattice[np.ix_(i0, i1)] * f[None, :]
    b = lattice[np.ix_(i1, i0)] * (1 - f)[None, :] + lattice[np.ix_(i1, i1)] * f[None, :]
    return a * (1 - f)[:, None] + b * f[:, None]


def fractal(rng, octaves=5, base=4):
    out, amp, total = np.zeros((N, N)), 1.0, 0.0
    for o in range(octaves):
        out += amp * value_noise(rng, base * 2 ** o)
        total += amp
        amp *= 0.5
    return out / total


def colourise(v, dark, light):
    v = np.clip(v, 0, 1)[..., None]
    return (np.array(dark) * (1 - v) + np.array(light) * v).clip(0, 255).astype(np.uint8)


def wood(seed, dark, light):
    rng = np.random.default_rng(seed)
    y = np.arange(N)[:, None] / N
    rings = np.sin(2 * np.pi * (8 * y + 1.5 * fractal(rng, 4, 2))) * 0.5 + 0.5
    grain = fractal(rng, 3, 16)
    return colourise(0.75 * rings ** 2 + 0.25 * grain, dark, light)


def stone(seed, dark, light, veins=0.0):
    rng = np.random.default_rng(seed)
    v = fractal(rng, 6, 4)
    if veins:
        x = np.arange(N)[None, :] / N
        v = v * (1 - veins) + veins * np.abs(np.sin(2 * np.pi * (2 * x + 3 * fractal(rng, 5, 2))))
    return colourise(v, dark, light)


def fabric(seed, a, b):
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:N, 0:N]
    weave = ((xx // 2 + yy // 2) % 2).astype(float)
    return colourise(0.6 * weave + 0.4 * fractal(rng, 3, 16), a, b)


def tiles(seed, grout, tile):
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:N, 0:N]
    line = ((xx % 32) < 2) | ((yy % 32) < 2)
    v = 0.8 + 0.2 * fractal(rng, 3, 8)
    img = colourise(v, (0, 0, 0), tile)
    img[line] = grout
    return img


def stripes(seed, a, b):
    rng = np.random.default_rng(seed)
    x = np.arange(N)[None, :].repeat(N, 0)
    v = ((x // 16) % 2).astype(float) * 0.85 + 0.15 * fractal(rng, 3, 8)
    return colourise(v, a, b)


TEXTURES = {
    "wood_light.png": lambda: wood(1, (150, 105, 60), (215, 175, 120)),
    "wood_dark.png": lambda: wood(2, (60, 35, 20), (120, 75, 40)),
    "marble.png": lambda: stone(3, (170, 170, 175), (245, 245, 240), veins=0.35),
    "granite.png": lambda: stone(4, (40, 40, 45), (150, 145, 140)),
    "concrete.png": lambda: stone(5, (110, 110, 105), (175, 172, 165)),
    "cork.png": lambda: stone(6, (140, 95, 55), (205, 160, 110)),
    "fabric_blue.png": lambda: fabric(7, (20, 40, 90), (70, 110, 180)),
    "fabric_red.png": lambda: fabric(8, (90, 15, 20), (190, 60, 55)),
    "fabric_green.png": lambda: fabric(9, (20, 70, 35), (90, 160, 90)),
    "tiles_white.png": lambda: tiles(10, (90, 90, 90), (235, 235, 230)),
    "tiles_blue.png": lambda: tiles(11, (230, 230, 230), (60, 100, 170)),
    "stripes_yellow.png": lambda: stripes(12, (60, 55, 40), (230, 200, 60)),
}


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "configs/textures"
    os.makedirs(out, exist_ok=True)
    for name, make in TEXTURES.items():
        write_png(os.path.join(out, name), make())
    print(f"wrote {len(TEXTURES)} textures to {out}")


if __name__ == "__main__":
    main()
