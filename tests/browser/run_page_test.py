"""Starts a real demcal server on a loopback port (fresh database) and runs the headless
Chromium test of the status page against it (tests/browser/page_test.mjs, playwright-core).

The screenshot goes to $DEMCAL_SCREENSHOT (default build/browser-test.png)."""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "api"))
from service_harness import ROOT, Server  # noqa: E402

with tempfile.TemporaryDirectory(prefix="demcal-browser-") as tmp:
    server = Server(tmp).start()
    try:
        env = dict(os.environ,
                   DEMCAL_URL=server.url,
                   DEMCAL_JOB_FILE=os.path.join(ROOT, "tests", "api", "tiny_calibration.json"),
                   DEMCAL_SCREENSHOT=os.environ.get("DEMCAL_SCREENSHOT", os.path.join(ROOT, "build", "browser-test.png")),
                   DEMCAL_TIMEOUT_S=os.environ.get("DEMCAL_TIMEOUT_S", "300"))
        rc = subprocess.call(["node", os.path.join(ROOT, "tests", "browser", "page_test.mjs")], env=env, cwd=ROOT)
    finally:
        server.stop()
    sys.exit(rc)
