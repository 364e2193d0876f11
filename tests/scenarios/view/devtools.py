#!/usr/bin/env python3
"""The page in headless Chromium driven over the DevTools protocol, in real time (the
browser tests' --dump-dom runs on virtual time, where the clock does not run and a
screenshot may come before the WebSocket's data).

    devtools.py bench CHROMIUM URL      URL with ?bench=1: the page draws every cycle once,
                                        timed; prints mean, median, p99 and max ms per draw
                                        (60 frames per second needs < 16.7 ms)
    devtools.py shot CHROMIUM URL OUT   waits until the page shows its last cycle
                                        (<body data-state="ended">), saves a PNG screenshot
    devtools.py dom CHROMIUM URL        waits the same way, prints the DOM as HTML

Traffic goes to 127.0.0.1 only.
"""
import base64
import json
import os
import re
import subprocess
import sys
import tempfile
import time
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wsclient import WsClient  # noqa: E402


def main():
    mode, chromium, url = sys.argv[1], sys.argv[2], sys.argv[3]
    # Chromium's helper processes may still write to the profile while it is removed: once the
    # page has been read, tearing the browser down must not fail the run.
    with tempfile.TemporaryDirectory(ignore_cleanup_errors=True) as profile:
        proc = subprocess.Popen([chromium, "--headless", "--disable-gpu", "--no-sandbox",
                                 "--no-first-run", f"--user-data-dir={profile}",
                                 "--disable-background-networking", "--disable-component-update",
                                 "--disable-sync", "--disable-extensions",
                                 "--remote-debugging-address=127.0.0.1",
                                 "--remote-debugging-port=0", "--window-size=1000,1000",
                                 "about:blank"], stderr=subprocess.PIPE, text=True)
        try:
            port = None
            for line in proc.stderr:
                m = re.search(r"DevTools listening on ws://127\.0\.0\.1:(\d+)/", line)
                if m:
                    port = int(m.group(1))
                    break
            targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list"))
            page = next(t for t in targets if t["type"] == "page")
            path = page["webSocketDebuggerUrl"].split(f":{port}", 1)[1]
            cdp = WsClient(port, path=path, timeout=60)
            ids = iter(range(1, 10**6))

            def call(method, **params):
                i = next(ids)
                cdp.send(json.dumps({"id": i, "method": method, "params": params}))
                while True:
                    m = json.loads(cdp.recv())
                    if m.get("id") == i:
                        return m.get("result", {})

            def js(expr):
                r = call("Runtime.evaluate", expression=expr, returnByValue=True)
                return r.get("result", {}).get("value")

            call("Emulation.setDeviceMetricsOverride", width=1000, height=960,
                 deviceScaleFactor=1, mobile=False)
            call("Page.navigate", url=url)
            want = "document.body && document.body.dataset." + ("bench" if mode == "bench" else "state")
            done = "done" if mode == "bench" else "ended"
            deadline = time.monotonic() + 120
            while js(want) != done:
                if time.monotonic() > deadline:
                    sys.exit(f"the page did not reach {done!r} in 120 s")
                time.sleep(0.2)
            if mode == "bench":
                d = json.loads(js("JSON.stringify(document.getElementById('bench').dataset)"))
                print(f"cycles drawn {d['frames']}: mean {d['mean']} ms, median {d['p50']} ms, "
                      f"p99 {d['p99']} ms, max {d['max']} ms per draw (60 fps needs < 16.7 ms); "
                      f"load {open('/proc/loadavg').read().split()[0]}")
            elif mode == "dom":
                print(js("document.documentElement.outerHTML"))
            else:
                time.sleep(0.3)  # one more animation frame painted
                png = base64.b64decode(call("Page.captureScreenshot", format="png")["data"])
                with open(sys.argv[4], "wb") as f:
                    f.write(png)
                print(f"screenshot {sys.argv[4]} ({len(png)} bytes)")
            cdp.close()
        finally:
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


if __name__ == "__main__":
    main()
