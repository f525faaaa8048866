"""The web build in a real browser: headless Chromium (Dawn's WebGPU on SwiftShader),
driven by Playwright. Run by scripts/test.sh after scripts/web.sh built target/web/.

0. Without WebGPU (Chromium without its flags): the page must say so, in `data-error` and
   in a visible message, with the canvas hidden (no blank canvas).
1. The inspector: waits until the page has drawn at least 3 frames (`<body data-frames>`)
   with no `data-error`, saves a screenshot and fails if it is blank (one colour).
2. Read-backs and files: a click in the viewport must bring the SH glyph's values back from
   the GPU (`data-picked`); picks an environment with the inspector's "Open environment…" button (the
   browser's file chooser) and waits until it lights the scene (`data-environment`); drops
   a scene file with the model and the environment it names on the canvas (as a person
   drags them from a file manager) and waits until the inspector shows that scene
   (`data-scene`); then drops an EXR environment. None may put a problem in the
   inspector's error banner (`data-problems`).
3. `?render=WxH`: waits for the page's offscreen render of the default scene
   (`data-render`, a PNG data URL) and saves it, for `proxygi compare` against lavapipe.

Usage: web_test.py SITE_DIR SCREENSHOT RENDER_PNG WIDTHxHEIGHT
"""

import base64
import functools
import http.server
import os
import sys
import threading

from PIL import Image
from playwright.sync_api import sync_playwright

# WebGPU on Linux is behind flags; SwiftShader needs no GPU (and no GPU sandbox). The
# compositor must run on Vulkan too (ANGLE on Vulkan, Vulkan on SwiftShader): with its
# default GL, Chromium 156 cannot share the WebGPU canvas's images with it, and the GPU
# process dies on the first presented frame ("A valid external Instance reference no
# longer exists").
FLAGS = [
    "--no-sandbox",
    "--disable-gpu-sandbox",
    "--enable-unsafe-webgpu",
    "--enable-features=Vulkan",
    "--use-angle=vulkan",
    "--use-vulkan=swiftshader",
]
VIEWPORT = {"width": 1600, "height": 1000}
# Every wait, screenshots included: a page on a slow host draws a frame in seconds, and each
# wait is for a frame count or a page state, never for a time.
TIMEOUT_MS = 240_000
# A pixel of the viewport (on the ground) in a 1600x1000 page.
VIEWPORT_PIXEL = (800, 700)
# Check 2's picker: the scene panel's "Open environment…" button in a 1600x1000 page (move
# it here when the panel's layout changes), and the file chosen.
PICKER_BUTTON = (198, 163)
PICKED_ENVIRONMENT = "assets/skies/sunset.exr"
# The scene of check 2: assets/scenes/fox.json names ../models/Fox.glb and
# ../skies/spiaggia_di_mondello_1k.hdr; dropped files are found by their names.
DROPPED_SCENE = "fox"
DROPPED_FILES = ["assets/scenes/fox.json", "assets/models/Fox.glb", "assets/skies/spiaggia_di_mondello_1k.hdr"]
# Then an environment on its own: a DWAB-compressed EXR (exr's decoder, single-threaded).
DROPPED_ENVIRONMENT = "assets/skies/courtyard.exr"
# Builds a DataTransfer of the files (name, base64) and drops it on the canvas.
DROP_JS = """(files) => {
    const transfer = new DataTransfer();
    for (const [name, data] of files) {
        const bytes = Uint8Array.from(atob(data), (c) => c.charCodeAt(0));
        transfer.items.add(new File([bytes], name));
    }
    const canvas = document.getElementById("proxygi_canvas");
    canvas.dispatchEvent(new DragEvent("drop", { dataTransfer: transfer, bubbles: true, cancelable: true }));
}"""


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def serve(site):
    handler = functools.partial(QuietHandler, directory=site)
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


def load(browser, url, condition):
    """Opens `url`, waits for `condition` or `data-error`; returns the page. Fails with
    the page's error and the console's last lines."""
    page = browser.new_page(viewport=VIEWPORT)
    page.console = []
    page.on("console", lambda m: page.console.append(f"{m.type}: {m.text}"))
    page.on("pageerror", lambda e: page.console.append(f"pageerror: {e}"))
    page.goto(url)
    wait(page, condition)
    return page


def wait(page, condition):
    """Waits for `condition` or `data-error` on `page`; fails on an error or a timeout."""
    failed = "document.body.dataset.error !== undefined || Number(document.body.dataset.problems) > 0"
    try:
        page.wait_for_function(f"{failed} || ({condition})", timeout=TIMEOUT_MS)
    except Exception as err:  # Playwright's TimeoutError
        sys.exit(f"{page.url}: timed out waiting for {condition}: {err}\n" + "\n".join(page.console[-20:]))
    error = page.evaluate("document.body.dataset.error || document.body.dataset.problem")
    if error is not None:
        sys.exit(f"{page.url}: the page reports an error: {error}\n" + "\n".join(page.console[-20:]))


def main():
    site, screenshot, render_png, size = sys.argv[1:5]
    server = serve(site)
    base = f"http://127.0.0.1:{server.server_address[1]}/"
    with sync_playwright() as p:
        plain = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True, args=["--no-sandbox"])
        page = plain.new_page(viewport=VIEWPORT)
        page.goto(base)
        page.wait_for_function("document.body.dataset.error !== undefined", timeout=TIMEOUT_MS)
        error = page.evaluate("document.body.dataset.error")
        shown = page.is_visible("#proxygi_message") and not page.is_visible("#proxygi_canvas")
        plain.close()
        if "WebGPU" not in error or not shown:
            sys.exit(f"without WebGPU the page must say so over a hidden canvas; it says: {error!r}")
        print(f"web: without WebGPU the page says: {error}")

        browser = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True, args=FLAGS)
        try:
            page = load(browser, base, "Number(document.body.dataset.frames) >= 3")
            page.screenshot(path=screenshot, timeout=TIMEOUT_MS)
            frames = page.evaluate("document.body.dataset.frames")
            colours = Image.open(screenshot).convert("RGB").getcolors(maxcolors=1 << 24)
            if colours is None or len(colours) < 2:
                sys.exit(f"{screenshot} is blank (one colour)")
            print(f"web: {frames} frames drawn, {len(colours)} colours in {screenshot}")

            # A click in the viewport picks a pixel: the SH glyph reads its O_p back from the
            # GPU without blocking (map_async), which `data-picked` reports once it arrived.
            page.mouse.move(*VIEWPORT_PIXEL)
            wait(page, f"Number(document.body.dataset.frames) >= {int(frames) + 1}")
            page.mouse.down()
            page.mouse.up()
            wait(page, "document.body.dataset.picked !== undefined")
            print(f"web: the SH glyph read texel {page.evaluate('document.body.dataset.picked')} back")
            frames = page.evaluate("document.body.dataset.frames")

            page.on("filechooser", lambda chooser: chooser.set_files([PICKED_ENVIRONMENT]))
            # egui acts on a click it has seen the pointer hover first.
            page.mouse.move(*PICKER_BUTTON)
            wait(page, f"Number(document.body.dataset.frames) >= {int(frames) + 1}")
            page.mouse.down()
            page.mouse.up()
            picked = os.path.basename(PICKED_ENVIRONMENT)
            try:
                wait(page, f"document.body.dataset.environment === '{picked}'")
            except SystemExit:
                print(f"no file chooser or no environment: 'Open environment…' is expected at {PICKER_BUTTON}")
                raise
            print(f"web: picked {picked} with the file chooser: it lights the scene")

            files = []
            for path in DROPPED_FILES:
                with open(path, "rb") as f:
                    files.append([os.path.basename(path), base64.b64encode(f.read()).decode()])
            page.evaluate(DROP_JS, files)
            drawn = int(frames) + 2
            condition = f"document.body.dataset.scene === '{DROPPED_SCENE}'"
            wait(page, f"{condition} && Number(document.body.dataset.frames) >= {drawn}")
            with open(DROPPED_ENVIRONMENT, "rb") as f:
                environment = os.path.basename(DROPPED_ENVIRONMENT)
                page.evaluate(DROP_JS, [[environment, base64.b64encode(f.read()).decode()]])
            wait(page, f"document.body.dataset.environment === '{environment}'")
            dropped_shot = screenshot.removesuffix(".png") + "-dropped.png"
            page.screenshot(path=dropped_shot, timeout=TIMEOUT_MS)
            names = ", ".join(name for name, _ in files)
            print(f"web: dropped {names}, then {environment}: the inspector shows both ({dropped_shot})")
            page.close()

            page = load(browser, f"{base}?render={size}", "document.body.dataset.render !== undefined")
            data = page.evaluate("document.body.dataset.render")
            ms = page.evaluate("document.body.dataset.renderMs")
            prefix = "data:image/png;base64,"
            if not data.startswith(prefix):
                sys.exit(f"data-render is not a PNG data URL: {data[:40]}...")
            with open(render_png, "wb") as f:
                f.write(base64.b64decode(data[len(prefix):]))
            print(f"web: rendered {size} offscreen in {ms} ms per frame (median) to {render_png}")
        finally:
            browser.close()
            server.shutdown()


if __name__ == "__main__":
    main()
