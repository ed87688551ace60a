"""Serves a log with `hmcl-view --web`, opens the web viewer in headless Chromium and takes
screenshots. Used by test_view_browser.py and to make the screenshots of docs/viewer.md:

  python view_in_browser.py --launcher build/hmcl-view --log RUN.lcmlog --map MAP --out shot.png [-- VIEWER ARGS]
"""
import argparse
import os
import signal
import subprocess
import sys
import time

import cdp_browser

MAGENTA_MIN_PIXELS = 30  # the estimate trail/arrow colour (255, 0, 255)


def magenta_pixels(png_path):
    import numpy as np
    from PIL import Image
    rgb = np.asarray(Image.open(png_path).convert("RGB")).astype(int)
    return int(np.count_nonzero((rgb[..., 0] > 200) & (rgb[..., 2] > 200) & (rgb[..., 1] < 90)))


class Served:
    """hmcl-view --web on a log; waits for 'log shown' (the whole log is in the server)."""

    def __init__(self, launcher, log, map_path, web_port, grpc_port, extra=(), timeout=300):
        self.web_port, self.grpc_port = web_port, grpc_port
        self.process = subprocess.Popen(
            [launcher, "--log", log, "--map", map_path, "--web", "--web-port", str(web_port),
             "--grpc-port", str(grpc_port), "--bind", "127.0.0.1", "--quiet", *extra],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env={**os.environ, "DISPLAY": ""})
        self.output = []
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            line = self.process.stdout.readline()
            if not line:
                raise RuntimeError("hmcl-view exited early:\n" + "".join(self.output))
            self.output.append(line)
            if "log shown; serving" in line:
                return
        raise TimeoutError("hmcl-view did not finish the log in time:\n" + "".join(self.output))

    @property
    def url(self):
        return (f"http://127.0.0.1:{self.web_port}/?url=rerun%2Bhttp://127.0.0.1:{self.grpc_port}/proxy")

    def stop(self):
        self.process.send_signal(signal.SIGINT)
        try:
            self.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        return self.process.returncode


def open_viewer(browser, url, screenshot_prefix, timeout=120, settle=8):
    """Navigates, then screenshots every few seconds until the estimate's magenta shows and
    `settle` more seconds passed. Returns (last screenshot, magenta pixels, grpc bytes, title)."""
    browser.page("Network.enable")
    browser.page("Page.enable")
    browser.page("Page.navigate", url=url)
    start, seen_at, shot, magenta, i = time.monotonic(), None, None, 0, 0
    while time.monotonic() - start < timeout:
        time.sleep(3)
        shot = browser.screenshot(f"{screenshot_prefix}_{i:02d}.png")
        i += 1
        magenta = magenta_pixels(shot)
        if magenta >= MAGENTA_MIN_PIXELS and seen_at is None:
            seen_at = time.monotonic()
        if seen_at is not None and time.monotonic() - seen_at >= settle:
            break
    title = browser.page("Runtime.evaluate", expression="document.title")["result"].get("value", "")
    return shot, magenta, grpc_bytes(browser, url), title


def grpc_bytes(browser, url):
    """Bytes the page received from the data server (the gRPC port in the viewer URL)."""
    grpc_port = url.rsplit(":", 1)[1].split("/")[0]
    grpc_requests = {e["params"]["requestId"] for e in browser.events
                     if e.get("method") == "Network.requestWillBeSent"
                     and f":{grpc_port}/" in e["params"]["request"]["url"]}
    # The data arrives as a long-running streamed response: count its chunks, not finished loads.
    return sum(e["params"].get("dataLength", 0) for e in browser.events
               if e.get("method") == "Network.dataReceived" and e["params"]["requestId"] in grpc_requests)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--launcher", required=True)
    p.add_argument("--log", required=True)
    p.add_argument("--map", required=True)
    p.add_argument("--out", required=True, help="final screenshot (PNG)")
    p.add_argument("--web-port", type=int, default=19090)
    p.add_argument("--grpc-port", type=int, default=19876)
    p.add_argument("--width", type=int, default=1600)
    p.add_argument("--height", type=int, default=900)
    p.add_argument("--settle", type=float, default=8, help="seconds to wait after the estimate shows")
    p.add_argument("extra", nargs="*", help="more hmcl-view arguments (after --)")
    args = p.parse_args()
    served = Served(args.launcher, args.log, args.map, args.web_port, args.grpc_port, args.extra)
    browser = cdp_browser.Browser(args.width, args.height)
    try:
        prefix = os.path.splitext(args.out)[0]
        shot, magenta, received, title = open_viewer(browser, served.url, prefix, timeout=120 + args.settle,
                                                     settle=args.settle)
        os.replace(shot, args.out)
        print(f"{args.out}: title {title!r}, {received} bytes from the data server, {magenta} magenta pixels")
    finally:
        browser.close()
        served.stop()


if __name__ == "__main__":
    sys.exit(main())
