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


def next_frame_player(page, timeout_ms=120_000):
    """window.lcPlayer of a frame not read before: the page publishes a new object every
    frame, so each one read is tagged and an untagged one is a new frame's."""
    waited = 0
    while waited < timeout_ms:
        player = page.evaluate(
            "(() => { const p = window.lcPlayer; if (!p || p.__read) return null; p.__read = true;"
            " return {position: p.position, yaw: p.yaw, pitch: p.pitch}; })()"
        )
        if player is not None:
            return player
        page.wait_for_timeout(50)
        waited += 50
    raise RuntimeError(f"no new frame in {timeout_ms} ms")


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


with sync_playwright() as p:
    scripted_run(p)
    touch_controls(p)
    bake_in_browser(p)
    startup_error(p)
    pixel_ratio_and_resize(p)
    without_webgpu(p)

if failures:
    print(f"{len(failures)} web check(s) failed", file=sys.stderr)
    sys.exit(1)
print("web checks passed")
