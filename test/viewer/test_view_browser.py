"""The web viewer in headless Chromium: hmcl-view --web serves the simulated run, Chromium opens the
served page, and the test checks the page loaded (title), received the recording from the data
server (bytes over the gRPC-web stream) and drew it (the estimate's magenta in the screenshot).
Screenshots stay in ARTIFACTS_DIR. Exits 77 (ctest: skipped) where no Chromium can run.
Usage: test_view_browser.py LAUNCHER DATA_DIR ARTIFACTS_DIR"""
import os
import shutil
import socket
import sys

import cdp_browser
import view_in_browser


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main():
    launcher, data_dir, artifacts = sys.argv[1:4]
    if cdp_browser.find_chromium() is None:
        print("SKIP: no chromium on PATH (Debian package chromium, installed by scripts/install_deps.sh)")
        return 77
    try:
        browser = cdp_browser.Browser()
    except Exception as e:  # no usable display stack, sandbox or shared memory: the browser cannot run here
        print(f"SKIP: chromium cannot run here: {e}")
        return 77
    shutil.rmtree(artifacts, ignore_errors=True)
    os.makedirs(artifacts)
    served = None
    try:
        served = view_in_browser.Served(launcher, os.path.join(data_dir, "result.lcmlog"),
                                        os.path.join(data_dir, "map.bt"), free_port(), free_port())
        shot, magenta, received, title = view_in_browser.open_viewer(browser, served.url,
                                                                     os.path.join(artifacts, "web_viewer"))
        print(f"page title {title!r}; {received} bytes from the data server; {magenta} magenta pixels; "
              f"last screenshot {shot}")
        failures = []
        if title != "Rerun Viewer":
            failures.append(f"page title {title!r}, expected 'Rerun Viewer'")
        if received < 1_000_000:
            failures.append(f"only {received} bytes from the data server (the recording is several MB)")
        if magenta < view_in_browser.MAGENTA_MIN_PIXELS:
            failures.append(f"{magenta} magenta pixels: the estimate was not drawn")
        for f in failures:
            print("FAIL:", f)
        return 1 if failures else 0
    finally:
        browser.close()
        if served is not None:
            rc = served.stop()
            print(f"hmcl-view exit code {rc}")


if __name__ == "__main__":
    sys.exit(main())
