"""Frame times of the web build in chromium (SwiftShader, headed on the X display, see
browser_test.py) for `scripts/web bench`: N scripted runs of `?path=tour&frames=F` at
640x360, each run's median frame time, as JSON on stdout. QUERY (optional) is added to
the page's URL (`set=render.scale=0.5`).

    bench.py BASE_URL RUNS FRAMES [QUERY]
"""
import json
import sys

from playwright.sync_api import sync_playwright

base, runs, frames = sys.argv[1].rstrip("/"), int(sys.argv[2]), int(sys.argv[3])
query = "&" + sys.argv[4] if len(sys.argv) > 4 else ""
medians = []
with sync_playwright() as p:
    browser = p.chromium.launch(executable_path="/usr/bin/chromium", headless=False,
                                args=["--enable-unsafe-swiftshader", "--ignore-gpu-blocklist", "--enable-unsafe-webgpu"])
    for _ in range(runs):
        page = browser.new_page(viewport={"width": 640, "height": 360}, device_scale_factor=1)
        page.goto(f"{base}/?path=tour&frames={frames}{query}")
        page.wait_for_function("window.lcReport !== undefined", timeout=600_000)
        report = page.evaluate("window.lcReport")
        if report.get("errors"):
            sys.exit(f"the page reported errors: {report['errors']}")
        medians.append(report["frame_ms_median"])
        page.close()
    browser.close()
print(json.dumps({"adapter": report.get("adapter"), "frame_ms_medians": medians}))
