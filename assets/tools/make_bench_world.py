#!/usr/bin/env python3
"""Writes assets/scenes/bench_world_N.ron for N = 1, 8 and 32: the culling benchmark's
levels (`game bench --compare world`), and assets/scenes/bench_crowd_4000.ron: the first
room with 4000 small dynamic cubes in the camera's view (CPU cost per draw).

A row of N rooms along +X, each 8 x 3 x 6 m inside, joined by doorways (1.2 x 2.2 m) in
the walls between them. Each room has its own floor, ceiling and walls (so a room's
draws are its own), a window in its north wall, two pillars, a crate and a mirror sphere
(4k triangles, most of a room's ~4.2k), and its own probe whose boxes are the room's
inner surfaces (the walls between rooms stand across the boundaries, 0.2 m thick). The
first room's window has a shutter, open (swung out against the wall outside) at the
start: `--switch r0_shutter=closed` shuts the window, for the judgement's timings. A
sun lights them all, its light leaning toward +X so that no room's shadows fall into the
rooms before it. The camera `main` stands in the first room looking at its end wall
(x = 0): it sees one room of N, and a frame that costs more with N pays for rooms
nobody sees. Standard library only; the output is the same byte for byte on every run
(`--check` exits 1 if a committed file differs).
"""
import os
import sys

SCENES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes")
COUNTS = (1, 8, 32)
LENGTH, HEIGHT, DEPTH = 8.0, 3.0, 6.0
WALL = 0.2
DOOR_W, DOOR_H = 1.2, 2.2
WINDOW_W, WINDOW_LOW, WINDOW_HIGH = 2.0, 1.0, 2.2


def path(n):
    return os.path.join(SCENES, f"bench_world_{n}.ron")


def cube(name, lo, hi, colour, roughness=0.7, metallic=0.0, interior=False):
    centre = [(a + b) / 2 for a, b in zip(lo, hi)]
    size = [b - a for a, b in zip(lo, hi)]
    r, g, b = colour
    role = ", shadow_role: Some(Interior)" if interior else ""
    return (
        f'        (name: "{name}", transform: (translation: ({centre[0]:.2f}, {centre[1]:.2f}, {centre[2]:.2f}), '
        f"scale: ({size[0]:.2f}, {size[1]:.2f}, {size[2]:.2f})), mesh: Some(Primitive(Cube)), "
        f"material: Some((base_color: Some(({r:.2f}, {g:.2f}, {b:.2f}, 1.0)), metallic: Some({metallic:.1f}), "
        f"roughness: Some({roughness:.2f}))){role}),"
    )


def cross_wall(name, x, door, colour):
    """The wall across the row at `x` (between two rooms, or an end), with a doorway in
    its middle when `door`."""
    lo_x, hi_x = x - WALL / 2, x + WALL / 2
    if not door:
        return [cube(name, (lo_x, 0.0, -WALL), (hi_x, HEIGHT, DEPTH + WALL), colour)]
    z0, z1 = (DEPTH - DOOR_W) / 2, (DEPTH + DOOR_W) / 2
    return [
        cube(f"{name}_a", (lo_x, 0.0, -WALL), (hi_x, HEIGHT, z0), colour),
        cube(f"{name}_b", (lo_x, 0.0, z1), (hi_x, HEIGHT, DEPTH + WALL), colour),
        cube(f"{name}_lintel", (lo_x, DOOR_H, z0), (hi_x, HEIGHT, z1), colour),
    ]


def shutter(w0, w1):
    """The first room's window shutter: closed, it fills the opening from `w0` to `w1`;
    open, it stands outside, turned against the wall at the opening's east side."""
    y = (WINDOW_LOW + WINDOW_HIGH) / 2
    size = f"scale: ({w1 - w0:.2f}, {WINDOW_HIGH - WINDOW_LOW:.2f}, {WALL:.2f})"
    closed = f"(translation: ({(w0 + w1) / 2:.2f}, {y:.2f}, {-WALL / 2:.2f}), {size})"
    half = (w1 - w0) / 2
    opened = (
        f"(translation: ({w1 + WALL / 2:.2f}, {y:.2f}, {-WALL - half:.2f}), "
        f"rotation_deg: (0.0, 90.0, 0.0), {size})"
    )
    return (
        f'        (name: "r0_shutter", transform: {opened}, mesh: Some(Primitive(Cube)), '
        "material: Some((base_color: Some((0.50, 0.35, 0.20, 1.0)), roughness: Some(0.80))), "
        f'switch: Some((states: [(name: "open", transform: {opened}), (name: "closed", transform: {closed})], '
        'initial: "open"))),'
    )


def room(i, n):
    x0 = i * LENGTH
    x1 = x0 + LENGTH
    mid = x0 + LENGTH / 2
    tint = (0.45 + 0.4 * (i % 3) / 2, 0.5 + 0.3 * (i % 2), 0.45 + 0.4 * (i % 4) / 3)
    stone = (0.55, 0.55, 0.58)
    r = f"r{i}"
    out = [
        cube(f"{r}_floor", (x0, -WALL, -WALL), (x1, 0.0, DEPTH + WALL), (0.32, 0.3, 0.3)),
        cube(f"{r}_ceiling", (x0, HEIGHT, -WALL), (x1, HEIGHT + WALL, DEPTH + WALL), (0.8, 0.8, 0.78)),
        cube(f"{r}_south", (x0, 0.0, DEPTH), (x1, HEIGHT, DEPTH + WALL), tint),
    ]
    # The north wall (z = 0) around a window opening in its middle.
    w0, w1 = mid - WINDOW_W / 2, mid + WINDOW_W / 2
    out += [
        cube(f"{r}_north_a", (x0, 0.0, -WALL), (w0, HEIGHT, 0.0), tint),
        cube(f"{r}_north_b", (w1, 0.0, -WALL), (x1, HEIGHT, 0.0), tint),
        cube(f"{r}_north_sill", (w0, 0.0, -WALL), (w1, WINDOW_LOW, 0.0), tint),
        cube(f"{r}_north_head", (w0, WINDOW_HIGH, -WALL), (w1, HEIGHT, 0.0), tint),
    ]
    # The wall at the room's west end: the first room's is the row's end; the others
    # have a doorway to the room before. The last room also closes the row's east end.
    out += cross_wall(f"{r}_west", x0, i > 0, tint)
    if i == n - 1:
        out += cross_wall(f"{r}_east", x1, False, tint)
    if i == 0:
        out.append(shutter(w0, w1))
    out += [
        cube(f"{r}_pillar_a", (x0 + 2.3, 0.0, 1.3), (x0 + 2.7, HEIGHT, 1.7), stone, interior=True),
        cube(f"{r}_pillar_b", (x0 + 5.3, 0.0, 4.3), (x0 + 5.7, HEIGHT, 4.7), stone, interior=True),
        cube(f"{r}_crate", (x0 + 5.6, 0.0, 0.8), (x0 + 6.4, 0.8, 1.6), (0.55, 0.38, 0.22), interior=True),
        f'        (name: "{r}_mirror_ball", transform: (translation: ({mid:.2f}, 0.8, {DEPTH / 2:.2f})), '
        "mesh: Some(Primitive(Sphere)), material: Some((base_color: Some((0.95, 0.95, 0.95, 1.0)), "
        "metallic: Some(1.0), roughness: Some(0.05))), shadow_role: Some(Interior)),",
        f'        (name: "{r}_probe", transform: (translation: ({mid:.2f}, {HEIGHT / 2:.2f}, {DEPTH / 2:.2f}), '
        f"scale: ({LENGTH - WALL:.2f}, {HEIGHT:.2f}, {DEPTH:.2f})), probe: Some((resolution: 64, "
        f"bake_point: Some(({mid:.2f}, 1.5, {DEPTH / 2 + 1.0:.2f})), blend_margin: 0.2))),",
    ]
    return out


def crowd():
    """The one-room level with a 10 x 20 x 20 grid of 6 cm dynamic cubes before the camera."""
    lines = scene(1).split("\n")
    lines[:4] = [
        "// The CPU cost per draw (written by assets/tools/make_bench_world.py; edit the script,",
        "// not this file): the culling benchmark's one room with 4000 small dynamic cubes in the",
        "// camera's view. `game bench assets/scenes/bench_crowd_4000.ron`.",
    ]
    end = lines.index("    ],")
    cubes = []
    for i in range(10):
        for j in range(20):
            for k in range(20):
                x, y, z = 1.2 + 0.4 * i, 0.3 + 0.12 * j, 0.6 + 0.25 * k
                cubes.append(
                    f'        (name: "cube_{i}_{j}_{k}", mobility: Dynamic, transform: (translation: ({x:.2f}, {y:.2f}, {z:.2f}), '
                    "scale: (0.06, 0.06, 0.06)), mesh: Some(Primitive(Cube)), "
                    "material: Some((base_color: Some((0.8, 0.3, 0.2, 1.0))))),"
                )
    return "\n".join(lines[:end] + cubes + lines[end:])


def scene(n):
    out = [
        f"// The culling benchmark, {n} room(s) (written by assets/tools/make_bench_world.py;",
        "// edit the script, not this file): a row of 8 x 3 x 6 m rooms joined by doorways, each",
        "// with its probe, a window, two pillars, a crate and a mirror sphere; the camera sees",
        "// the first room only. `game bench --compare world`.",
        "(",
        "    settings: (ambient: (sky: (0.5, 0.6, 0.8), ground: (0.3, 0.27, 0.24), intensity: 0.35)),",
        "    entities: [",
    ]
    for i in range(n):
        out += room(i, n)
    out.append(
        '        (name: "sun", transform: (translation: (2.0, 20.0, -8.0), look_at: Some((6.0, 0.0, 4.0))), '
        "light: Some((kind: Directional, color: (1.0, 0.95, 0.85), intensity: 3.0))),"
    )
    out.append(
        '        (name: "main", transform: (translation: (6.5, 1.6, 3.0), look_at: Some((0.0, 1.2, 3.0))), '
        "camera: Some((fov_y_deg: 70.0))),"
    )
    out += ["    ],", ")", ""]
    return "\n".join(out)


def main():
    check = "--check" in sys.argv[1:]
    failed = False
    files = [(path(n), scene(n)) for n in COUNTS]
    files.append((os.path.join(SCENES, "bench_crowd_4000.ron"), crowd()))
    for out, text in files:
        if check:
            with open(out, encoding="utf-8") as f:
                if f.read() != text:
                    print(f"{out} differs from what the script writes", file=sys.stderr)
                    failed = True
            continue
        with open(out, "w", encoding="utf-8") as f:
            f.write(text)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
