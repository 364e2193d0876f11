#!/usr/bin/env python3
"""The view server refuses what it must and survives many pages at once.

    robustness_test.py COSEARCH ROOT [--soak SECONDS] [--clients N]

Without --soak: paths outside the page, malformed, oversized and body-carrying HTTP requests,
and malformed, binary and oversized WebSocket messages are each refused, and the server then
still serves; frames are a few KB at most. With --soak S: N clients (default 32) connect,
ask for the runs, open episodes, scrub (random frame chunks) and disconnect (half of them
abruptly) for S seconds; the server must still serve afterwards with its resident memory
flat (growth under 4 MB after a warm-up round). Prints every figure it checks.
Traffic goes to 127.0.0.1 only.
"""
import argparse
import os
import random
import re
import socket
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wsclient import Closed, WsClient  # noqa: E402


def rss_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")


def http(port, raw, timeout=5.0):
    """Sends raw bytes, returns the status line (b"" when the server just closed)."""
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    try:
        s.sendall(raw)
        data = b""
        while b"\r\n" not in data:
            chunk = s.recv(4096)
            if not chunk:
                break
            data += chunk
        return data.split(b"\r\n", 1)[0].decode(errors="replace")
    except (ConnectionResetError, BrokenPipeError):
        return ""
    finally:
        s.close()


def get(port, path):
    return http(port, f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n".encode())


def expect(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        sys.exit(1)


def refusals(port):
    expect(" 200 " in get(port, "/"), "GET / serves the page")
    for path in ["/../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/index.html/..", "//etc/passwd",
                 "/page/index.html", "/ws.js", "/CMakeLists.txt"]:
        st = get(port, path)
        expect(" 404 " in st, f"GET {path} -> {st!r}")
    st = http(port, b"POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 3\r\n\r\nabc")
    expect(" 413 " in st or " 405 " in st, f"POST with a body -> {st!r}")
    st = http(port, b"DELETE / HTTP/1.1\r\nHost: x\r\n\r\n")
    expect(" 405 " in st, f"DELETE -> {st!r}")
    st = http(port, b"GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + b"a" * 20000 + b"\r\n\r\n")
    expect(" 431 " in st or st == "", f"20 KB of headers -> {st!r}")
    st = http(port, b"\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03garbage\r\n\r\n")
    expect(" 400 " in st or st == "", f"binary garbage (a TLS hello) -> {st!r}")
    st = http(port, b"GET / HTTP/9.9 nonsense\r\n\r\n")
    expect(" 400 " in st or st == "", f"a malformed request line -> {st!r}")
    st = http(port, b"GET /other HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                    b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n")
    expect(" 404 " in st, f"a WebSocket upgrade outside /ws -> {st!r}")

    def ws_refused(send, what):
        c = WsClient(port)
        send(c)
        code = None
        try:
            for _ in range(4):
                c.recv()
        except Closed as e:
            code = e.code
        except OSError:
            code = "reset"
        c.sock.close()
        expect(code is not None, f"{what} -> closed ({code})")

    ws_refused(lambda c: c.send("hello server"), "a malformed WebSocket message")
    ws_refused(lambda c: c.send("frames 1 100000"), "frames with a count over the limit")
    ws_refused(lambda c: c.send_frame(0x2, b"\x00\x01\x02"), "a binary WebSocket message")
    ws_refused(lambda c: c.send("open 1 " + "9" * 2000), "a 2 KB WebSocket message")
    ws_refused(lambda c: c.send_frame(0x1, b"runs", fin=False) or c.send_frame(0x0, b"x" * 400),
               "a fragmented message over the limit")
    ws_refused(lambda c: c.send_frame(0x1, b"\xff\xfe"), "invalid UTF-8 text")

    c = WsClient(port)
    c.send("open 99999 0")
    m = c.recv_json()
    expect(m["type"] == "error" and "no such run" in m["error"], f"open of a missing run -> {m}")
    c.send("open 1 0")
    h = c.recv_json()
    expect(h["type"] == "header" and h["cycles"] > 0, f"open 1 0 -> header of {h['cycles']} cycles")
    sizes = []
    for start in range(1, h["cycles"] + 1, 64):
        c.send(f"frames {start} 64")
        raw = c.recv()
        import json
        for f in json.loads(raw)["frames"]:
            sizes.append(len(json.dumps(f, separators=(",", ":"))))
    expect(len(sizes) == h["cycles"], f"{len(sizes)} frames for {h['cycles']} cycles")
    print(f"     frame bytes: mean {sum(sizes) / len(sizes):.0f}, max {max(sizes)}"
          f" (header {len(str(h))} bytes)")
    expect(max(sizes) <= 4096, "every frame is at most 4 KB")
    c.close()
    expect(" 200 " in get(port, "/"), "after all that, GET / still serves")


def soak(port, pid, seconds, clients, cycles, episodes):
    stop = time.monotonic() + seconds
    counts = {"sessions": 0, "messages": 0, "errors": 0}
    lock = threading.Lock()

    def client(seed):
        rnd = random.Random(seed)
        while time.monotonic() < stop:
            try:
                c = WsClient(port, timeout=10)
                c.send("runs")
                c.recv()
                c.send(f"open 1 {rnd.randrange(episodes)}")
                c.recv()
                n = 2
                for _ in range(rnd.randrange(1, 12)):
                    c.send(f"frames {rnd.randrange(1, cycles + 1)} {rnd.randrange(1, 65)}")
                    c.recv()
                    n += 1
                if rnd.random() < 0.5:
                    c.close()
                else:
                    c.sock.close()  # vanish without a close frame
                with lock:
                    counts["sessions"] += 1
                    counts["messages"] += n
            except (OSError, Closed):
                with lock:
                    counts["errors"] += 1

    threads = [threading.Thread(target=client, args=(k,)) for k in range(clients)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return counts


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cosearch")
    ap.add_argument("root")
    ap.add_argument("--soak", type=float, default=0)
    ap.add_argument("--clients", type=int, default=32)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        db = os.path.join(tmp, "view.db")
        subprocess.run([args.cosearch, "run", os.path.join(args.root, "scenarios/paper.ini"),
                        "--episodes", "2", "--seed", "5", "--trace", "full", "--db", db, "--quiet"],
                       check=True, stdout=subprocess.DEVNULL)
        log = open(os.path.join(tmp, "server.log"), "w+")
        srv = subprocess.Popen([args.cosearch, "view", db, "--port", "0", "--idle-timeout", "5"],
                               stdout=log, stderr=subprocess.STDOUT)
        try:
            port = None
            for _ in range(300):
                log.seek(0)
                m = re.search(r"127\.0\.0\.1:(\d+)", log.read())
                if m:
                    port = int(m.group(1))
                    break
                time.sleep(0.05)
            expect(port is not None, "the server prints its address")
            if args.soak <= 0:
                refusals(port)
            else:
                c = WsClient(port)
                c.send("open 1 0")
                cycles = c.recv_json()["cycles"]
                c.close()
                soak(port, srv.pid, 2.0, args.clients, cycles, 2)  # warm-up: caches, arenas
                time.sleep(0.5)
                before = rss_kb(srv.pid)
                t0 = time.monotonic()
                counts = soak(port, srv.pid, args.soak, args.clients, cycles, 2)
                wall = time.monotonic() - t0
                time.sleep(0.5)
                after = rss_kb(srv.pid)
                print(f"     {args.clients} clients, {wall:.1f} s: {counts['sessions']} sessions, "
                      f"{counts['messages']} messages answered, {counts['errors']} failed; "
                      f"RSS {before} kB before, {after} kB after ({after - before:+d} kB); "
                      f"load {open('/proc/loadavg').read().split()[0]}")
                expect(counts["sessions"] > args.clients, "the clients got through sessions")
                expect(counts["errors"] <= counts["sessions"] // 100,
                       "at most 1% of sessions failed")
                expect(after - before < 4096, "resident memory flat (growth < 4 MB)")
                expect(" 200 " in get(port, "/"), "the server still serves")
                c = WsClient(port)
                c.send("runs")
                expect(c.recv_json()["type"] == "runs", "and still answers on /ws")
                c.close()
            expect(srv.poll() is None, "the server is still running")
        finally:
            srv.terminate()
            srv.wait(timeout=10)


if __name__ == "__main__":
    main()
