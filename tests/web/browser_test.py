"""The web build in a real browser: Debian's chromium, driven through Playwright (the
PyPI package, launched with executable_path, so nothing is downloaded).

    browser_test.py BASE_URL OUT_DIR

Checks, each failing the run (exit 1) with what it saw:
1. `?path=tour&frames=60&set=bake.relights_per_frame=0`: 60 frames, no console errors, a sane `window.lcReport`, and
   `window.lcFramePng` (written to OUT_DIR/web-frame.png; tests/web/run compares it with
   the native frame).
2. Touch, in free play: a drag on the right half turns the view; one on the virtual
   stick (left half) walks the player.
3. Lights the served bakes were not lit with (`set=ambient.intensity=0.5`, in the light
   key): the page relights the three probes and bakes none. A scene with no served bake
   (`scene=bench_world_1`): the page says it bakes in the browser, with a progress bar,
   and runs.
4. Without --enable-unsafe-webgpu the page says in words that WebGPU is needed.
5. A start-up error (`scene=nosuch`) shows on the page, naming the file.
6. The canvas's drawing buffer follows the device pixel ratio and a resize to portrait
   (an orientation change).
7. A phone (Chromium's emulation: 412x915 CSS pixels, device pixel ratio 2.625, touch,
   mobile, portrait): the HUD is in touch mode and words its hints as gestures and
   buttons (never "click" or a key); the walking stick is drawn faint at rest and, under
   a thumb, where it went down (the HUD's report, and the pixels of the ring against
   the same view without it); by the door the action button names what it will do and
   switches the door; the render scale is dynamic by default there, follows
   `set=render.scale=0.5`, and a scale out of range is an error on the page naming it.

Chromium runs headed on the X display (tests/web/run starts Xvfb): in headless mode this
chromium (156) loses the WebGPU device at the first present to a canvas, even for a
page that only clears it, so headless cannot show the canvas the player sees.
"""
import base64
import json
import math
import sys
import time

from playwright.sync_api import sync_playwright

BASE, OUT = sys.argv[1].rstrip("/"), sys.argv[2]
CHROMIUM = "/usr/bin/chromium"
# SwiftShader is chromium's software GPU; it is "unsafe" only in that it runs web content
# on the CPU, which is what a machine without a GPU has.
SOFTWARE_GPU = ["--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"]
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def launch(p, webgpu=True):
    args = SOFTWARE_GPU + (["--enable-unsafe-webgpu"] if webgpu else [])
    return p.chromium.launch(executable_path=CHROMIUM, headless=False, args=args)


def console_of(page):
    messages = []
    page.on("console", lambda m: messages.append((m.type, m.text)))
    page.on("pageerror", lambda e: messages.append(("pageerror", str(e))))
    return messages


def scripted_run(p):
    browser = launch(p)
    page = browser.new_page(viewport={"width": 640, "height": 360}, device_scale_factor=1)
    messages = console_of(page)
    started = time.time()
    # Relights off, on both sides of the comparison (tests/web/run): the frame is then drawn
    # from the native bakes, which is what the comparison holds. A radiance relit (or
    # baked) in the browser is SwiftShader's prefilter's, whose filtering moves the frame's
    # FLIP mean from 0.011 to 0.048 (relit) or 0.053 (baked there) against native.
    page.goto(f"{BASE}/?path=tour&frames=60&set=bake.relights_per_frame=0")
    page.wait_for_function("window.lcReport !== undefined", timeout=600_000)
    report = page.evaluate("window.lcReport")
    png = page.evaluate("window.lcFramePng || null")
    page.screenshot(path=f"{OUT}/web-page.png")
    browser.close()
    json.dump({"report": report, "console": messages}, open(f"{OUT}/web-report.json", "w"), indent=1)
    print(f"scripted run: {time.time() - started:.1f} s; report: {json.dumps(report)}")
    errors = [m for m in messages if m[0] in ("error", "pageerror")]
    check(report.get("frames") == 60, f"60 frames (got {report.get('frames')})")
    check(not errors and report.get("errors") == [], f"no console errors (got {errors or report.get('errors')})")
    median = report.get("frame_ms_median")
    check(isinstance(median, (int, float)) and 0 < median < 60_000, f"frame_ms_median is a time ({median})")
    check(report.get("backend") == "BrowserWebGpu", f"backend BrowserWebGpu ({report.get('backend')})")
    check(report.get("adapter") not in (None, "", "unknown"), f"the report names the adapter ({report.get('adapter')})")
    crystals = report.get("crystals", {})
    check(crystals.get("total") == 6 and crystals.get("collected", 0) >= 1,
          f"crystals: the tour picks up crystal_1 of 6 ({crystals})")
    check("forward" in report.get("cpu_ms", {}), f"per-pass times ({report.get('cpu_ms')})")
    check(report.get("baked_in_browser") == 0, "the served (native) bakes were current: nothing baked in the browser")
    check(bool(png) and png.startswith("data:image/png;base64,"), "lcFramePng is a PNG data URL")
    if png:
        with open(f"{OUT}/web-frame.png", "wb") as f:
            f.write(base64.b64decode(png.split(",", 1)[1]))


def flat(p):
    return (p[0], p[2])


def touch(cdp, kind, points):
    cdp.send("Input.dispatchTouchEvent", {
        "type": kind,
        "touchPoints": [{"x": x, "y": y, "id": i} for i, (x, y) in enumerate(points)],
    })


def next_frame_global(page, name, timeout_ms=120_000):
    """window[name] of a frame not read before: the page publishes a new object every
    frame, so each one read is tagged and an untagged one is a new frame's."""
    waited = 0
    while waited < timeout_ms:
        value = page.evaluate(
            f"(() => {{ const v = window.{name}; if (!v || v.__read) return null; v.__read = true; return v; }})()"
        )
        if value is not None:
            return value
        page.wait_for_timeout(50)
        waited += 50
    raise RuntimeError(f"no new frame in {timeout_ms} ms")


def next_frame_player(page):
    """window.lcPlayer of a new frame: position, yaw, pitch."""
    return next_frame_global(page, "lcPlayer")


def touch_controls(p):
    browser = launch(p)
    context = browser.new_context(viewport={"width": 640, "height": 360}, has_touch=True, is_mobile=True)
    page = context.new_page()
    messages = console_of(page)
    page.goto(f"{BASE}/")
    page.wait_for_function("window.lcPlayer !== undefined", timeout=600_000)
    cdp = context.new_cdp_session(page)
    # Wait until the player has settled from the camera's height onto the floor (it may
    # slide a little doing so) before measuring what the touches do. Settled means the
    # same position in three frames running: counted in frames, not seconds, since on a
    # slow software GPU (4x MSAA on SwiftShader) one frame can outlast any fixed interval.
    before = next_frame_player(page)
    still = 0
    for _ in range(300):
        now = next_frame_player(page)
        still = still + 1 if now["position"] == before["position"] else 0
        before = now
        if still >= 3:
            break
    # A drag on the right half looks (to the right).
    touch(cdp, "touchStart", [(450, 180)])
    for step in range(1, 9):
        touch(cdp, "touchMove", [(450 + step * 12, 180)])
        page.wait_for_timeout(60)
    touch(cdp, "touchEnd", [])
    page.wait_for_timeout(800)
    turned = page.evaluate("window.lcPlayer")
    dyaw = abs(turned["yaw"] - before["yaw"])
    moved_by_look = math.dist(turned["position"], before["position"])
    check(dyaw > 0.05, f"a drag on the right half turns the view (yaw {before['yaw']:.3f} -> {turned['yaw']:.3f})")
    check(moved_by_look < 0.05, f"looking does not walk ({moved_by_look:.3f} m)")
    # The stick: a touch on the left half, pushed up, walks forward while held.
    touch(cdp, "touchStart", [(150, 260)])
    for step in range(1, 5):
        touch(cdp, "touchMove", [(150, 260 - step * 15)])
        page.wait_for_timeout(50)
    page.wait_for_timeout(2500)
    touch(cdp, "touchEnd", [])
    page.wait_for_timeout(500)
    walked = page.evaluate("window.lcPlayer")
    dist = math.dist(flat(walked["position"]), flat(turned["position"]))
    check(dist > 0.3, f"the stick walks the player ({dist:.2f} m, "
          f"{[round(v, 2) for v in turned['position']]} -> {[round(v, 2) for v in walked['position']]})")
    check(abs(walked["yaw"] - turned["yaw"]) < 1e-3, "walking does not turn")
    errors = [m for m in messages if m[0] in ("error", "pageerror")]
    check(not errors, f"no console errors in free play ({errors})")
    page.screenshot(path=f"{OUT}/web-touch.png")
    browser.close()


def bake_in_browser(p):
    browser = launch(p)
    page = browser.new_page(viewport={"width": 640, "height": 360}, device_scale_factor=1)
    messages = console_of(page)
    seen = []
    page.expose_function("lcSawStatus", lambda text: seen.append(text))
    page.add_init_script("""
        new MutationObserver(() => {
            const s = document.getElementById('lc-status');
            if (s) window.lcSawStatus(s.innerText);
        }).observe(document, { subtree: true, childList: true, characterData: true });
    """)
    page.goto(f"{BASE}/?set=ambient.intensity=0.5&frames=3")
    page.wait_for_function("window.lcReport !== undefined", timeout=600_000)
    report = page.evaluate("window.lcReport")
    check(report.get("frames") == 3 and report.get("relit_in_browser") == 3 and report.get("baked_in_browser") == 0,
          f"another light: the 3 served probes relit, none baked ({report.get('frames')} frames, "
          f"{report.get('relit_in_browser')} relit, {report.get('baked_in_browser')} baked)")
    check(not any("in the browser" in t for t in seen), f"and the page says no bake ({seen[-3:]})")
    seen.clear()
    page.goto(f"{BASE}/?scene=bench_world_1&frames=3")
    page.wait_for_function("window.lcReport !== undefined", timeout=600_000)
    report = page.evaluate("window.lcReport")
    browser.close()
    baking = [t for t in seen if "in the browser" in t]
    check(report.get("frames") == 3 and report.get("baked_in_browser") == 1,
          f"no served bake: its probe baked in the browser, then it runs ({report.get('frames')} frames, "
          f"{report.get('baked_in_browser')} baked)")
    check(bool(baking), f"the page says it bakes in the browser ({baking[:1] or seen[-3:]})")
    errors = [m for m in messages if m[0] in ("error", "pageerror")]
    check(not errors, f"no console errors while baking ({errors})")


def startup_error(p):
    browser = launch(p)
    page = browser.new_page(viewport={"width": 640, "height": 360})
    page.goto(f"{BASE}/?scene=nosuch&frames=5")
    page.wait_for_function("window.lcReport !== undefined", timeout=120_000)
    report = page.evaluate("window.lcReport")
    text = page.evaluate("document.getElementById('lc-error').innerText")
    visible = page.evaluate("getComputedStyle(document.getElementById('lc-error')).display") != "none"
    browser.close()
    check(visible and "assets/scenes/nosuch.ron" in text and report.get("frames") == 0 and report.get("errors"),
          f"a start-up error shows on the page and in lcReport ({text!r})")


def pixel_ratio_and_resize(p):
    browser = launch(p)
    context = browser.new_context(viewport={"width": 400, "height": 300}, device_scale_factor=2)
    page = context.new_page()
    messages = console_of(page)
    page.goto(f"{BASE}/")
    page.wait_for_function("window.lcPlayer !== undefined", timeout=600_000)
    size = lambda: page.evaluate("[document.getElementById('lc-canvas').width, document.getElementById('lc-canvas').height]")
    page.wait_for_timeout(500)
    landscape = size()
    page.set_viewport_size({"width": 300, "height": 400})
    # The next frames pick it up (a SwiftShader frame at this size takes a second or so).
    try:
        page.wait_for_function(
            "document.getElementById('lc-canvas').width == 600 && document.getElementById('lc-canvas').height == 800",
            timeout=30_000)
    except Exception:
        pass
    page.wait_for_timeout(1500)
    portrait = size()
    errors = [m for m in messages if m[0] in ("error", "pageerror")]
    page.screenshot(path=f"{OUT}/web-portrait.png")
    browser.close()
    check(landscape == [800, 600], f"the canvas is the window at devicePixelRatio 2 ({landscape}, expected [800, 600])")
    check(portrait == [600, 800], f"it follows a turn to portrait ({portrait}, expected [600, 800])")
    check(not errors, f"no console errors after the resize ({errors})")


def without_webgpu(p):
    browser = launch(p, webgpu=False)
    page = browser.new_page(viewport={"width": 640, "height": 360})
    page.goto(f"{BASE}/?path=tour&frames=60")
    page.wait_for_function("window.lcReport !== undefined", timeout=120_000)
    text = page.evaluate("document.getElementById('lc-error').innerText")
    visible = page.evaluate("getComputedStyle(document.getElementById('lc-error')).display") != "none"
    page.screenshot(path=f"{OUT}/web-no-webgpu.png")
    browser.close()
    check(visible and "needs WebGPU" in text and "--enable-unsafe-webgpu" in text,
          f"without WebGPU the page says so and how to get it ({text!r})")


def next_hud(page):
    """window.lcHud of a new frame (the HUD's report)."""
    return next_frame_global(page, "lcHud", timeout_ms=300_000)


def hud_until(page, ok, frames=200):
    """The first new lcHud that `ok` accepts within `frames` frames, else the last one."""
    hud = next_hud(page)
    for _ in range(frames):
        if ok(hud):
            break
        hud = next_hud(page)
    return hud


def png_rgb(data):
    """(width, height, rows of RGB tuples) of an 8-bit RGB or RGBA PNG (a screenshot), with
    the standard library alone."""
    import struct
    import zlib
    pos, chunks, width, height, channels = 8, [], 0, 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and colour in (2, 6), f"PNG depth {depth} colour type {colour}"
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            chunks.append(body)
        pos += 12 + length
    raw = zlib.decompress(b"".join(chunks))
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        kind, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = prev[i]
            c = prev[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x * channels:x * channels + 3]) for x in range(width)])
        prev = line
    return width, height, rows


def ring_pixels(page, stick):
    """RGB of 16 points on the stick's ring (each the brightest within 3 px of the ring
    across it: the stroke is 3 px wide), from a screenshot of the square around it."""
    cx, cy, r = stick["centre"][0], stick["centre"][1], stick["radius"]
    box = {"x": cx - r - 8, "y": cy - r - 8, "width": 2 * r + 16, "height": 2 * r + 16}
    width, height, rows = png_rgb(page.screenshot(clip=box))
    scale = width / box["width"]
    out = []
    for a in [i * math.pi / 8 for i in range(16)]:
        across = [(round((r + 8 + (r + d) * math.cos(a)) * scale), round((r + 8 + (r + d) * math.sin(a)) * scale))
                  for d in (-3, -2, -1, 0, 1, 2, 3)]
        out.append(max((rows[min(y, height - 1)][min(x, width - 1)] for x, y in across), key=sum))
    return out


def phone(p):
    browser = launch(p)
    context = browser.new_context(viewport={"width": 412, "height": 915}, device_scale_factor=2.625,
                                  is_mobile=True, has_touch=True)
    page = context.new_page()
    messages = console_of(page)
    # The page as a phone opens it, but 4x MSAA off and at the bottom of the dynamic
    # range from the start: SwiftShader draws a full 1082x2402 frame in seconds, and the
    # controls under test do not depend on what the frame costs.
    page.goto(f"{BASE}/?camera=door_view&set=msaa=1&set=render.scale=0.5")
    page.wait_for_function("window.lcHud !== undefined", timeout=600_000)
    page.set_default_timeout(120_000)
    cdp = context.new_cdp_session(page)
    # By the door once the player has settled onto the floor.
    hud = hud_until(page, lambda h: h.get("action") == "Switch alcove_door to open")
    lines = [line for line in hud.get("hud_lines", []) if line]
    print(f"phone: input {hud.get('input')}, lines {lines}, action {hud.get('action')!r}, "
          f"scale {hud.get('render_scale')} of {hud.get('render_size')} dynamic {hud.get('render_dynamic')}")
    check(hud.get("input") == "touch", f"the HUD is in touch mode on a phone ({hud.get('input')})")
    words = " ".join(lines)
    check("drag to look" in words and "thumb" in words and "click" not in words.lower()
          and "E:" not in words and "WASD" not in words,
          f"its hints name gestures and buttons, never a click or a key ({lines})")
    check(any("tap" in line and "Switch alcove_door to open" in line for line in lines),
          f"by the door the HUD names the button to tap ({lines})")
    stick = hud.get("stick") or {}
    check(bool(stick) and not stick.get("held"), f"the stick is shown at rest, unheld ({stick})")
    check(hud.get("render_dynamic") is True,
          f"the render scale is dynamic by default on a phone (dynamic {hud.get('render_dynamic')})")
    button = page.evaluate("(() => { const b = document.getElementById('lc-action');"
                           " return [getComputedStyle(b).display, b.innerText]; })()")
    check(button == ["block", "Switch alcove_door to open"], f"the action button shows what it does ({button})")
    # A thumb down on the left half, still (inside the dead zone: it does not walk).
    at = (100, 560)
    held_there = {"centre": list(at), "radius": stick.get("radius", 56)}
    page.wait_for_timeout(500)
    bare = ring_pixels(page, held_there)
    touch(cdp, "touchStart", [at])
    held = hud_until(page, lambda h: (h.get("stick") or {}).get("held"))
    page.wait_for_timeout(500)
    page.screenshot(path=f"{OUT}/web-phone.png")
    stick = held.get("stick") or {}
    check(stick.get("held") and stick.get("centre") == list(at),
          f"the stick's ring is drawn where the thumb went down ({stick})")
    ring = ring_pixels(page, stick)
    brighter = sum(1 for a, b in zip(ring, bare) if sum(a) > sum(b) + 30)
    check(brighter >= 12, f"the ring shows in the picture ({brighter} of 16 ring points brighter than without it)")
    touch(cdp, "touchMove", [(at[0], at[1] - 40)])
    moved = hud_until(page, lambda h: (h.get("stick") or {}).get("knob", [0, 0])[1] < at[1] - 30)
    knob = (moved.get("stick") or {}).get("knob")
    check(knob is not None and knob[1] < at[1] - 30, f"the knob follows the thumb ({knob})")
    touch(cdp, "touchEnd", [])
    # The action button switches the door.
    page.tap("#lc-action")
    after = hud_until(page, lambda h: h.get("action") == "Switch alcove_door to closed")
    check(after.get("action") == "Switch alcove_door to closed",
          f"the action button opened the door ({after.get('action')!r})")
    errors = [m for m in messages if m[0] in ("error", "pageerror")]
    check(not errors, f"no console errors on the phone ({errors})")
    # A fixed render scale.
    page.goto(f"{BASE}/?camera=door_view&set=msaa=1&set=render.scale=0.5")
    page.wait_for_function("window.lcHud !== undefined", timeout=600_000)
    hud = hud_until(page, lambda h: h.get("render_size", [0])[0] > 0 and h.get("frames", 0) > 3)
    canvas = page.evaluate("[document.getElementById('lc-canvas').width, document.getElementById('lc-canvas').height]")
    half = [round(canvas[0] * 0.5), round(canvas[1] * 0.5)]
    check(hud.get("render_scale") == 0.5 and hud.get("render_size") == half,
          f"set=render.scale=0.5 draws half the canvas ({hud.get('render_scale')}, {hud.get('render_size')} of {canvas})")
    page.goto(f"{BASE}/?set=render.scale=7")
    page.wait_for_function("window.lcReport !== undefined", timeout=120_000)
    text = page.evaluate("document.getElementById('lc-error').innerText")
    check("render.scale" in text, f"a render scale out of range is an error on the page naming it ({text!r})")
    browser.close()


with sync_playwright() as p:
    scripted_run(p)
    phone(p)
    touch_controls(p)
    bake_in_browser(p)
    startup_error(p)
    pixel_ratio_and_resize(p)
    without_webgpu(p)

if failures:
    print(f"{len(failures)} web check(s) failed", file=sys.stderr)
    sys.exit(1)
print("web checks passed")
