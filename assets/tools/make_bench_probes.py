#!/usr/bin/env python3
"""Writes assets/scenes/bench_probes_32.ron: the bake-judgement benchmark's scene.

`game bench --judge assets/scenes/bench_probes_32.ron` times how long judging every
probe's bake takes (at load, and per switch). This is a four-by-eight grid of 4 m rooms,
each with its own probe (32 in all), joined by doorways, and a switchable shutter in the
first room: a level of many rooms, which a text editor should not have to lay out by
hand. Standard library only; the output is the same byte for byte on every run
(`--check` exits 1 if the committed file differs).
"""
import os
import sys

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes", "bench_probes_32.ron")
COLS, ROWS, ROOM, HEIGHT = 8, 4, 4.0, 3.0


def box(name, centre, size, colour):
    (x, y, z), (sx, sy, sz) = centre, size
    r, g, b = colour
    return (
        f'        (name: "{name}", transform: (translation: ({x:.2f}, {y:.2f}, {z:.2f}), '
        f"scale: ({sx:.2f}, {sy:.2f}, {sz:.2f})), mesh: Some(Primitive(Cube)), "
        f"material: Some((base_color: Some(({r:.2f}, {g:.2f}, {b:.2f}, 1.0)), roughness: Some(0.7)))),"
    )


def wall_with_door(name, centre, along_x, colour):
    """A wall across the room boundary with a 1.2 m wide, 2.2 m high doorway."""
    x, z = centre
    half = (ROOM - 1.2) / 2
    lines = []
    for side, offset in (("a", -(0.6 + half / 2)), ("b", 0.6 + half / 2)):
        c = (x + offset, HEIGHT / 2, z) if along_x else (x, HEIGHT / 2, z + offset)
        s = (half, HEIGHT, 0.2) if along_x else (0.2, HEIGHT, half)
        lines.append(box(f"{name}_{side}", c, s, colour))
    c = (x, 2.2 + (HEIGHT - 2.2) / 2, z)
    s = (1.2, HEIGHT - 2.2, 0.2) if along_x else (0.2, HEIGHT - 2.2, 1.2)
    lines.append(box(f"{name}_lintel", c, s, colour))
    return lines


def scene():
    out = [
        "// The bake-judgement benchmark (written by assets/tools/make_bench_probes.py; edit",
        "// the script, not this file): a 4 x 8 grid of 4 m rooms joined by doorways, one probe",
        "// each (32), a sun, and a switchable shutter in room r0c0. `game bench --judge`.",
        "(",
        "    settings: (ambient: (sky: (0.5, 0.6, 0.8), ground: (0.3, 0.27, 0.24), intensity: 0.35)),",
        "    entities: [",
    ]
    width, depth = COLS * ROOM, ROWS * ROOM
    out.append(box("floor", (width / 2, -0.1, depth / 2), (width, 0.2, depth), (0.3, 0.3, 0.32)))
    out.append(box("roof", (width / 2, HEIGHT + 0.1, depth / 2), (width, 0.2, depth), (0.8, 0.8, 0.8)))
    out.append(box("wall_north", (width / 2, HEIGHT / 2, -0.1), (width, HEIGHT, 0.2), (0.7, 0.6, 0.5)))
    out.append(box("wall_south", (width / 2, HEIGHT / 2, depth + 0.1), (width, HEIGHT, 0.2), (0.7, 0.6, 0.5)))
    out.append(box("wall_west", (-0.1, HEIGHT / 2, depth / 2), (0.2, HEIGHT, depth), (0.7, 0.6, 0.5)))
    out.append(box("wall_east", (width + 0.1, HEIGHT / 2, depth / 2), (0.2, HEIGHT, depth), (0.7, 0.6, 0.5)))
    for r in range(ROWS):
        for c in range(COLS):
            x, z = (c + 0.5) * ROOM, (r + 0.5) * ROOM
            tint = (0.4 + 0.5 * (c % 3) / 2, 0.4 + 0.5 * (r % 2), 0.4 + 0.5 * ((c + r) % 4) / 3)
            if c + 1 < COLS:
                out += wall_with_door(f"wall_r{r}c{c}_east", ((c + 1) * ROOM, z), False, tint)
            if r + 1 < ROWS:
                out += wall_with_door(f"wall_r{r}c{c}_south", (x, (r + 1) * ROOM), True, tint)
            out.append(box(f"plinth_r{r}c{c}", (x + 0.8, 0.4, z - 0.8), (0.6, 0.8, 0.6), tint))
            out.append(
                f'        (name: "probe_r{r}c{c}", transform: (translation: ({x:.2f}, 1.5, {z:.2f}), '
                f"scale: ({ROOM:.2f}, {HEIGHT:.2f}, {ROOM:.2f})), probe: Some((resolution: 32, "
                f"bake_point: Some(({x:.2f}, 1.5, {z:.2f})), blend_margin: 0.25))),"
            )
    out.append(
        '        (name: "shutter", transform: (translation: (2.0, 1.1, 3.0), scale: (1.2, 2.2, 0.1)), '
        "mesh: Some(Primitive(Cube)), material: Some((base_color: Some((0.5, 0.35, 0.2, 1.0)))), "
        'switch: Some((states: [(name: "open", hidden: true), (name: "closed")], initial: "open"))),'
    )
    out.append(
        '        (name: "sun", transform: (translation: (10.0, 20.0, 6.0), look_at: Some((16.0, 0.0, 8.0))), '
        "light: Some((kind: Directional, color: (1.0, 0.95, 0.85), intensity: 3.0))),"
    )
    out.append(
        '        (name: "main", transform: (translation: (2.0, 1.6, 2.0), look_at: Some((30.0, 1.0, 14.0))), '
        "camera: Some((fov_y_deg: 70.0))),"
    )
    out += ["    ],", ")", ""]
    return "\n".join(out)


def main():
    text = scene()
    if "--check" in sys.argv[1:]:
        with open(OUT, encoding="utf-8") as f:
            if f.read() != text:
                print(f"{OUT} differs from what the script writes", file=sys.stderr)
                sys.exit(1)
        return
    with open(OUT, "w", encoding="utf-8") as f:
        f.write(text)


if __name__ == "__main__":
    main()
