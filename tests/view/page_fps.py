#!/usr/bin/env python3
"""How long the page takes to draw one cycle, in real time, in headless Chromium driven over
the DevTools protocol (the browser tests use virtual time, where the clock does not run).

    page_fps.py CHROMIUM URL      (URL with ?bench=1: the page draws every cycle once, timed)

Prints the cycles drawn and the mean, 99th percentile and largest time per draw in ms; 60
frames per second needs each draw under 16.7 ms. Traffic goes to 127.0.0.1 only.
"""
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
    chromium, url = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as profile:
        proc = subprocess.Popen([chromium, "--headless", "--disable-gpu", "--no-sandbox",
                                 "--no-first-run", f"--user-data-dir={profile}",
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

            call("Page.navigate", url=url)
            deadline = time.monotonic() + 120
            while js("document.body && document.body.dataset.bench") != "done":
                if time.monotonic() > deadline:
                    sys.exit("the page did not finish its bench in 120 s")
                time.sleep(0.2)
            b = js("JSON.stringify(document.getElementById('bench').dataset)")
            d = json.loads(b)
            print(f"cycles drawn {d['frames']}: mean {d['mean']} ms, p99 {d['p99']} ms, "
                  f"max {d['max']} ms per draw (60 fps needs < 16.7 ms); "
                  f"load {open('/proc/loadavg').read().split()[0]}")
            cdp.close()
        finally:
            proc.terminate()
            proc.wait(timeout=10)


if __name__ == "__main__":
    main()
