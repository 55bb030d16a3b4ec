#!/usr/bin/env python3
"""Writes the meshes and textures of the demo level, "Frost Hall", into assets/.

Run from anywhere: `python3 assets/tools/make_level.py` (standard library only, so the
output is reproducible byte for byte; `--check` regenerates into memory and exits 1 if
any committed file differs). The level's layout (walls, probes, lights, crystals) is
the scene file assets/scenes/default.ron; this tool makes what a text file cannot
reasonably hold:

- models/pillar.gltf        octagonal ice-stone column, base and capital, floor to ceiling
- models/ice_sculpture.gltf a cluster of hexagonal ice prisms with pointed tips (refractive)
- models/crystal.gltf       a hexagonal bipyramid (the glowing collectible)
- models/crate.gltf         a crate with bevelled plank faces (the dynamic sleds)
- textures/ice_floor.png    frozen floor: blue-white ice with crack lines
- textures/frost_stone.png  blue-grey ashlar blocks for the walls
- textures/crate_wood.png   planks

All meshes are flat-shaded triangles (facets are the look of ice and cut stone), with
UVs in metres / tile so textures keep their size. glTF buffers are embedded as base64
data URIs, one file per model.
"""
import base64
import json
import math
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(__file__))
from make_textures import hash01, png_bytes  # noqa: E402

ASSETS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


# ---------------------------------------------------------------- mesh building


class Mesh:
    """Flat-shaded triangle soup with per-face normals (vertices are not shared)."""

    def __init__(self):
        self.positions, self.normals, self.uvs, self.indices = [], [], [], []

    def tri(self, a, b, c, uv=None):
        n = normalize(cross(sub(b, a), sub(c, a)))
        if uv is None:
            uv = planar_uv(n, (a, b, c))
        base = len(self.positions)
        for p, t in zip((a, b, c), uv):
            self.positions.append(p)
            self.normals.append(n)
            self.uvs.append(t)
        self.indices += [base, base + 1, base + 2]

    def quad(self, a, b, c, d, uv=None):
        """Counter-clockwise a, b, c, d seen from the front."""
        if uv is None:
            n = normalize(cross(sub(b, a), sub(c, a)))
            uv = planar_uv(n, (a, b, c, d))
        self.tri(a, b, c, (uv[0], uv[1], uv[2]))
        self.tri(a, c, d, (uv[0], uv[2], uv[3]))

    def box(self, lo, hi, tile=1.0):
        (x0, y0, z0), (x1, y1, z1) = lo, hi
        p = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
        for f in ((4, 5, 6, 7), (1, 0, 3, 2), (5, 1, 2, 6), (0, 4, 7, 3), (7, 6, 2, 3), (0, 1, 5, 4)):
            a, b, c, d = (p[i] for i in f)
            n = normalize(cross(sub(b, a), sub(c, a)))
            self.quad(a, b, c, d, planar_uv(n, (a, b, c, d), tile))


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def normalize(a):
    length = math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2) or 1.0
    return (a[0] / length, a[1] / length, a[2] / length)


def planar_uv(n, points, tile=1.0):
    """World-aligned UVs along the normal's dominant axis, one repeat per `tile` m."""
    ax = max(range(3), key=lambda i: abs(n[i]))
    u_axis, v_axis = {0: (2, 1), 1: (0, 2), 2: (0, 1)}[ax]
    return [(p[u_axis] / tile, -p[v_axis] / tile) for p in points]


def rotate(p, axis, angle):
    """Rodrigues rotation of p about a unit axis through the origin."""
    c, s = math.cos(angle), math.sin(angle)
    k = axis
    kxp = cross(k, p)
    kdp = k[0] * p[0] + k[1] * p[1] + k[2] * p[2]
    return tuple(p[i] * c + kxp[i] * s + k[i] * kdp * (1 - c) for i in range(3))


def prism(mesh, sides, radius, y0, y1, tile, tip=0.0, cap_bottom=True, twist=0.0):
    """A vertical n-gon prism from y0 to y1; `tip` > 0 ends it in a point that high."""
    ring = [(math.cos(twist + 2 * math.pi * i / sides) * radius, math.sin(twist + 2 * math.pi * i / sides) * radius) for i in range(sides)]
    side_len = 2 * radius * math.sin(math.pi / sides)
    for i in range(sides):
        (xa, za), (xb, zb) = ring[i], ring[(i + 1) % sides]
        u0, u1 = i * side_len / tile, (i + 1) * side_len / tile
        a, b = (xa, y0, za), (xb, y0, zb)
        c, d = (xb, y1, zb), (xa, y1, za)
        # Ring runs counter-clockwise seen from above: outward faces are b, a, d, c.
        mesh.quad(b, a, d, c, [(u1, -y0 / tile), (u0, -y0 / tile), (u0, -y1 / tile), (u1, -y1 / tile)])
        if tip > 0:
            apex = (0.0, y1 + tip, 0.0)
            mesh.tri(c, d, apex)
        else:
            mesh.tri((0.0, y1, 0.0), c, d)
        if cap_bottom:
            mesh.tri((0.0, y0, 0.0), a, b)


# ---------------------------------------------------------------- the models


def pillar():
    """Floor (y = 0) to ceiling (y = 5): square plinth, octagonal shaft, capital."""
    m = Mesh()
    m.box((-0.45, 0.0, -0.45), (0.45, 0.3, 0.45), tile=2.0)
    m.box((-0.38, 0.3, -0.38), (0.38, 0.42, 0.38), tile=2.0)
    prism(m, 8, 0.3, 0.42, 4.5, 2.0, cap_bottom=False)
    m.box((-0.38, 4.5, -0.38), (0.38, 4.65, 0.38), tile=2.0)
    m.box((-0.5, 4.65, -0.5), (0.5, 5.0, 0.5), tile=2.0)
    return m


def ice_sculpture():
    """Seven hexagonal ice prisms leaning out of a common root, the tallest 1.5 m."""
    m = Mesh()
    shards = [  # (tilt deg, heading deg, radius, height, tip)
        (0, 0, 0.16, 1.05, 0.38),
        (22, 10, 0.11, 0.75, 0.26),
        (28, 85, 0.09, 0.6, 0.22),
        (18, 160, 0.12, 0.8, 0.28),
        (32, 230, 0.08, 0.5, 0.18),
        (25, 300, 0.10, 0.65, 0.22),
        (40, 200, 0.07, 0.35, 0.14),
    ]
    for n, (tilt, heading, radius, height, tip) in enumerate(shards):
        shard = Mesh()
        prism(shard, 6, radius, -0.05, height, 0.5, tip=tip, twist=0.4 * n)
        h = math.radians(heading)
        axis = normalize((math.cos(h), 0.0, math.sin(h)))
        for i in range(0, len(shard.positions), 3):
            tri = [rotate(p, axis, math.radians(tilt)) for p in shard.positions[i : i + 3]]
            m.tri(*tri, uv=shard.uvs[i : i + 3])
    return m


def crystal():
    """A hexagonal bipyramid 0.5 m tall, centred on the origin."""
    m = Mesh()
    ring = [(math.cos(2 * math.pi * i / 6) * 0.13, 0.0, math.sin(2 * math.pi * i / 6) * 0.13) for i in range(6)]
    top, bottom = (0.0, 0.3, 0.0), (0.0, -0.2, 0.0)
    for i in range(6):
        a, b = ring[i], ring[(i + 1) % 6]
        m.tri(b, a, top)
        m.tri(a, b, bottom)
    return m


def crate():
    """A 1 m crate centred on the origin: a core box with raised plank rims per face."""
    m = Mesh()
    m.box((-0.46, -0.46, -0.46), (0.46, 0.46, 0.46), tile=1.0)
    r, t = 0.5, 0.08
    # Twelve edge battens, each a box along one edge.
    for axis in range(3):
        for s1 in (-1, 1):
            for s2 in (-1, 1):
                lo, hi = [0.0] * 3, [0.0] * 3
                others = [i for i in range(3) if i != axis]
                lo[axis], hi[axis] = -r, r
                for o, s in zip(others, (s1, s2)):
                    lo[o], hi[o] = (r - t, r) if s > 0 else (-r, -r + t)
                m.box(tuple(lo), tuple(hi), tile=1.0)
    return m


# ---------------------------------------------------------------- glTF writer


def gltf(mesh, name, material):
    def pack(fmt, rows):
        return b"".join(struct.pack(fmt, *r) for r in rows)

    pos = pack("<3f", mesh.positions)
    nrm = pack("<3f", mesh.normals)
    uv = pack("<2f", mesh.uvs)
    idx = struct.pack("<%dI" % len(mesh.indices), *mesh.indices)
    blob = pos + nrm + uv + idx
    views, accessors, offset = [], [], 0
    for data, target in ((pos, 34962), (nrm, 34962), (uv, 34962), (idx, 34963)):
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(data), "target": target})
        offset += len(data)
    count = len(mesh.positions)
    # min and max of the stored float32 values, exactly: glTF validators compare them.
    stored = [struct.unpack("<3f", pos[k : k + 12]) for k in range(0, len(pos), 12)]
    lo = [min(p[i] for p in stored) for i in range(3)]
    hi = [max(p[i] for p in stored) for i in range(3)]
    accessors.append({"bufferView": 0, "componentType": 5126, "count": count, "type": "VEC3", "min": lo, "max": hi})
    accessors.append({"bufferView": 1, "componentType": 5126, "count": count, "type": "VEC3"})
    accessors.append({"bufferView": 2, "componentType": 5126, "count": count, "type": "VEC2"})
    accessors.append({"bufferView": 3, "componentType": 5125, "count": len(mesh.indices), "type": "SCALAR"})
    doc = {
        "asset": {"version": "2.0", "generator": "lc-engine assets/tools/make_level.py", "copyright": "lc-engine project, CC0-1.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": name, "mesh": 0}],
        "meshes": [{"name": name, "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}],
        "materials": [material],
        "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": views,
        "accessors": accessors,
    }
    if "pbrMetallicRoughness" in material and "baseColorTexture" in material["pbrMetallicRoughness"]:
        doc["samplers"] = [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}]
        doc["images"] = [{"uri": material.pop("_image")}]
        doc["textures"] = [{"sampler": 0, "source": 0}]
    return (json.dumps(doc, indent=1, sort_keys=True) + "\n").encode()


def textured(name, image, roughness, color=(1, 1, 1, 1)):
    return {
        "name": name,
        "_image": image,
        "pbrMetallicRoughness": {"baseColorFactor": list(color), "baseColorTexture": {"index": 0}, "metallicFactor": 0.0, "roughnessFactor": roughness},
    }


# ---------------------------------------------------------------- textures


def smooth_noise(x, y, cell, seed):
    """Value noise: bilinear between hashed lattice values, period-safe for 256 px."""
    gx, gy = x / cell, y / cell
    x0, y0 = int(math.floor(gx)), int(math.floor(gy))
    fx, fy = gx - x0, gy - y0
    fx, fy = fx * fx * (3 - 2 * fx), fy * fy * (3 - 2 * fy)
    period = max(1, 256 // cell)

    def h(i, j):
        return hash01(i % period, j % period, seed)

    top = h(x0, y0) * (1 - fx) + h(x0 + 1, y0) * fx
    bottom = h(x0, y0 + 1) * (1 - fx) + h(x0 + 1, y0 + 1) * fx
    return top * (1 - fy) + bottom * fy


def crack_distance(x, y, cell, seed):
    """Distance to the nearest Voronoi cell border (wrapping at 256 px): ice cracks."""
    period = 256 // cell
    cx, cy = x // cell, y // cell
    best, second = 1e9, 1e9
    for j in range(cy - 1, cy + 2):
        for i in range(cx - 1, cx + 2):
            px = (i + hash01(i % period, j % period, seed)) * cell
            py = (j + hash01(i % period, j % period, seed + 7)) * cell
            d = math.hypot(x - px, y - py)
            if d < best:
                best, second = d, best
            elif d < second:
                second = d
    return (second - best) * 0.5


def ice_floor(x, y):
    depth = 0.55 * smooth_noise(x, y, 64, 11) + 0.3 * smooth_noise(x, y, 16, 12) + 0.15 * hash01(x, y, 13)
    crack = crack_distance(x, y, 64, 21)
    fine = crack_distance(x, y, 32, 22)
    line = max(0.0, 1.0 - crack / 1.6) * 0.55 + max(0.0, 1.0 - fine / 0.9) * 0.25
    base = (150 + 50 * depth, 185 + 40 * depth, 215 + 30 * depth)
    return tuple(min(255, int(c + (255 - c) * line)) for c in base) + (255,)


def frost_stone(x, y):
    """Ashlar: 4 courses of blocks, offset every other course, frosted mortar."""
    course = y // 64
    bx = (x + (32 if course % 2 else 0)) % 256
    block = bx // 64
    lx, ly = bx % 64, y % 64
    if lx < 2 or ly < 2:
        return (150, 162, 178, 255)
    tint = 0.85 + 0.15 * hash01(block, course, 31)
    grain = 0.85 + 0.1 * smooth_noise(x, y, 8, 32) + 0.05 * hash01(x, y, 33)
    base = (168, 182, 200)
    return tuple(int(c * tint * grain) for c in base) + (255,)


def crate_wood(x, y):
    plank = y // 32
    grain = 0.75 + 0.15 * math.sin((x + 40 * hash01(plank, 0, 41)) * 0.09 + 3 * smooth_noise(x, y, 16, 42)) + 0.1 * hash01(x, y, 43)
    if y % 32 < 2:
        grain *= 0.45
    return tuple(min(255, int(c * grain)) for c in (170, 118, 70)) + (255,)


# ---------------------------------------------------------------- main


def outputs():
    stone = "../textures/frost_stone.png"
    ice = {"name": "ice", "pbrMetallicRoughness": {"baseColorFactor": [0.85, 0.95, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.05}}
    glow = {
        "name": "crystal_glow",
        "pbrMetallicRoughness": {"baseColorFactor": [0.4, 0.9, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.2},
        "emissiveFactor": [0.3, 0.9, 1.0],
    }
    yield "models/pillar.gltf", gltf(pillar(), "pillar", textured("frost_stone", stone, 0.75))
    yield "models/ice_sculpture.gltf", gltf(ice_sculpture(), "ice_sculpture", ice)
    yield "models/crystal.gltf", gltf(crystal(), "crystal", glow)
    yield "models/crate.gltf", gltf(crate(), "crate", textured("crate_wood", "../textures/crate_wood.png", 0.8))
    yield "textures/ice_floor.png", png_bytes(256, 256, ice_floor)
    yield "textures/frost_stone.png", png_bytes(256, 256, frost_stone)
    yield "textures/crate_wood.png", png_bytes(128, 128, crate_wood)


def main():
    check = "--check" in sys.argv[1:]
    stale = []
    for rel, data in outputs():
        path = os.path.join(ASSETS, rel)
        if check:
            try:
                with open(path, "rb") as f:
                    same = f.read() == data
            except OSError:
                same = False
            if not same:
                stale.append(rel)
            continue
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "wb") as f:
            f.write(data)
        print("wrote", os.path.normpath(path))
    if stale:
        print("out of date (run python3 assets/tools/make_level.py):", ", ".join(stale))
        sys.exit(1)


if __name__ == "__main__":
    main()
