#!/usr/bin/python3
"""The reward service under attack, with its default limits (the test suite's service test runs the
same attacks with modest numbers):

1. 64 slow clients (headers, then one byte of the body a second) and, beside them, a flood of 500
   concurrent /score_batch requests: /health's latency throughout (sampled every 50 ms), the
   flood's answers (200 or 429, never a reset), and what became of the slow clients (408).
2. The pixel-budget attack: 32 concurrent requests, each 7 frames of a 12 KB PNG that decodes to
   2048 x 2048 (within the per-request budget, 8 of them beyond the server's), and one request of
   400 such frames (refused 413 from the headers): the server's peak resident memory (VmHWM)
   against its idle memory plus the budget (max_pixels_in_flight x 3 bytes).

Usage: service_attack_bench.py DENSEREWARD_BINARY FIXTURE_SCORER_DIR   (the `flaky` fixture decodes)
"""
import base64
import io
import json
import socket
import statistics
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

import PIL.Image


def start(args):
    server = subprocess.Popen([sys.argv[1], "--plugin-path", sys.argv[2], "serve", "--scorer", "flaky", "--port", "0"]
                              + args, stdout=subprocess.PIPE, text=True)
    url = server.stdout.readline().split()[-1]
    return server, url


def post(url, path, body, timeout=60):
    request = urllib.request.Request(url + path, data=body, headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=timeout) as r:
            return r.status
    except urllib.error.HTTPError as e:
        return e.code
    except OSError as e:
        return type(e).__name__


def rss_kb(pid, field):
    for line in open(f"/proc/{pid}/status"):
        if line.startswith(field + ":"):
            return int(line.split()[1])
    return 0


def png_b64(side, colour):
    buf = io.BytesIO()
    PIL.Image.new("RGB", (side, side), colour).save(buf, "PNG")
    return base64.b64encode(buf.getvalue()).decode(), len(buf.getvalue())


small, _ = png_b64(64, (30, 60, 90))
item = {"instruction": "x", "frames": [small], "frame_index": 0, "episode_length": 2}

# 1. Slow clients and a flood.
server, url = start([])
try:
    host, port = url[len("http://"):].split(":")
    slow = []
    for _ in range(64):
        s = socket.create_connection((host, int(port)))
        s.sendall(b"POST /score HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 1000000\r\n\r\n")
        slow.append(s)
    stop = threading.Event()
    health = []

    def dribble():
        while not stop.is_set():
            for s in slow:
                try:
                    s.send(b" ")
                except OSError:
                    pass
            stop.wait(1.0)

    def probe():
        while not stop.is_set():
            t0 = time.perf_counter()
            try:
                with urllib.request.urlopen(url + "/health", timeout=30) as r:
                    r.read()
                health.append(time.perf_counter() - t0)
            except OSError:
                health.append(float("inf"))
            stop.wait(0.05)

    threads = [threading.Thread(target=dribble), threading.Thread(target=probe)]
    for t in threads:
        t.start()
    time.sleep(1.0)
    answers = []
    lock = threading.Lock()
    body = json.dumps({"items": [item] * 4}).encode()

    def one():
        code = post(url, "/score_batch", body)
        with lock:
            answers.append(code)

    t0 = time.perf_counter()
    flood = [threading.Thread(target=one) for _ in range(500)]
    for t in flood:
        t.start()
    for t in flood:
        t.join()
    flood_s = time.perf_counter() - t0
    time.sleep(11)  # past the request timeout, so the slow clients' fate is known
    stop.set()
    for t in threads:
        t.join()
    cut = 0
    for s in slow:
        s.settimeout(2)
        try:
            cut += s.recv(64).startswith(b"HTTP/1.1 408")
        except OSError:
            pass
        s.close()
    others = sorted({a for a in answers if a not in (200, 429)}, key=str)
    print("| attack | /health samples | p50 | p99 | max | outcome |")
    print("|---|---|---|---|---|---|")
    print(f"| 64 slow clients + 500 concurrent /score_batch | {len(health)} | {1000 * statistics.median(health):.1f} ms | "
          f"{1000 * sorted(health)[int(0.99 * len(health))]:.1f} ms | {1000 * max(health):.1f} ms | flood in {flood_s:.2f} s: "
          f"{answers.count(200)} scored, {answers.count(429)} 429, other {others or 'none'}; {cut} of 64 slow clients cut (408) |")
finally:
    server.terminate()
    server.wait(timeout=10)

# 2. The pixel-budget attack.
server, url = start([])
try:
    time.sleep(0.5)
    idle_kb = rss_kb(server.pid, "VmRSS")
    bomb, size = png_b64(2048, (40, 40, 40))
    seven = json.dumps({"instruction": "x", "frames": [bomb] * 7, "frame_index": 0, "episode_length": 2}).encode()
    answers = []
    lock = threading.Lock()

    def one():
        code = post(url, "/score", seven)
        with lock:
            answers.append(code)

    attack = [threading.Thread(target=one) for _ in range(32)]
    for t in attack:
        t.start()
    for t in attack:
        t.join()
    big = post(url, "/score", json.dumps({"instruction": "x", "frames": [bomb] * 400}).encode())
    peak_kb = rss_kb(server.pid, "VmHWM")
    budget_kb = (1 << 26) * 3 // 1024
    print()
    print("| pixel attack | answers | idle RSS | peak RSS (VmHWM) | limit: 2 x idle + budget |")
    print("|---|---|---|---|---|")
    print(f"| 32 x 7 frames of a {size // 1024} KB PNG of 2048 x 2048, then 400 frames | "
          f"{answers.count(200)} scored, {answers.count(429)} 429, {answers.count(413)} 413; 400 frames: {big} | "
          f"{idle_kb / 1024:.0f} MB | {peak_kb / 1024:.0f} MB | {(2 * idle_kb + budget_kb) / 1024:.0f} MB "
          f"({'within' if peak_kb <= 2 * idle_kb + budget_kb else 'OVER'}) |")
finally:
    server.terminate()
    server.wait(timeout=10)
