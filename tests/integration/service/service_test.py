#!/usr/bin/python3
"""The reward service against a live server on loopback, through the stdlib example client:
scores one and a batch of 28, refuses bad requests with 400 and keeps serving, reports latency;
then as a hostile client would (modest numbers here; tests/bench/service_attack_bench.py has the
full ones): nesting, a pixel bomb, slow and idle clients, a flood, and option ranges.
Usage: service_test.py DENSEREWARD_BINARY CLIENT_DIR FIXTURE_SCORER_DIR"""
import base64
import io
import json
import os
import socket
import struct
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

import PIL.Image

sys.path.insert(0, sys.argv[2])
from reward_client import RewardClient, ServiceError, png_from_rgb  # noqa: E402


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def b64(data):
    return base64.b64encode(data).decode()


def run_concurrently(target, n):
    """`target` in n threads at once; returns when every one has finished."""
    threads = [threading.Thread(target=target) for _ in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def expect_json_error(url, body, status, text):
    """A request answered `status` with a JSON body whose "error" holds `text`."""
    request = urllib.request.Request(url, data=body, headers={"Content-Type": "application/json"})
    try:
        urllib.request.urlopen(request, timeout=30)
    except urllib.error.HTTPError as e:
        payload = e.read()
        try:
            message = json.loads(payload)["error"]
        except (ValueError, KeyError):
            fail(f"{url}: HTTP {e.code} without a JSON error: {payload[:200]!r}")
        if e.code != status or text not in message:
            fail(f"{url}: expected {status} with '{text}', got {e.code} '{message}'")
        return
    fail(f"{url}: expected {status}, got success")


def expect_400(call, text):
    try:
        call()
    except ServiceError as e:
        if e.status != 400 or text not in e.message:
            fail(f"expected 400 with '{text}', got {e.status} '{e.message}'")
        return
    fail(f"expected 400 with '{text}', got success")


server = subprocess.Popen([sys.argv[1], "serve", "--scorer", "time_linear", "--port", "0", "--max-batch", "64",
                           "--max-in-flight", "16"],
                          stdout=subprocess.PIPE, text=True)
try:
    line = server.stdout.readline()
    if "serving time_linear on http://127.0.0.1:" not in line:
        fail("server did not start: " + line)
    client = RewardClient(line.split()[-1], timeout=10)
    if client.health()["status"] != "ok":
        fail("health")
    if client.describe()["history_length"] != 0:
        fail("describe")
    png = png_from_rgb(64, 64, bytes(range(256)) * 48)
    r = client.score("put the lemon in the bowl", [png], frame_index=5, episode_length=11)
    if abs(r - 0.5) > 1e-9:
        fail(f"time_linear of frame 5 of 11 is {r}")
    items = [RewardClient.item("put the lemon in the bowl", [png, png], frame_index=i, episode_length=28) for i in range(28)]
    rewards, errors = client.score_batch(items)
    if len(rewards) != 28 or any(e is not None for e in errors) or abs(rewards[27] - 1.0) > 1e-9:
        fail(f"batch: {rewards} {errors}")
    # A frame the scorer cannot score is an error entry, not a zero.
    rewards, errors = client.score_batch([RewardClient.item("x", [png])])
    if rewards != [None] or "episode length" not in errors[0]:
        fail(f"scorer error in a batch: {rewards} {errors}")
    # Bad requests: 400 with a message, and the server keeps serving.
    expect_400(lambda: client._call("/score", {"frames": ["AAAA"]}), "missing string field 'instruction'")
    expect_400(lambda: client._call("/score", {"instruction": "x", "frames": ["not base64 !!"]}), "not valid base64")
    expect_400(lambda: client._call("/score", {"instruction": "x", "frames": ["aGVsbG8="]}), "not a PNG or JPEG")
    expect_400(lambda: client._call("/score", {"instruction": "x", "frames": []}), "missing field 'frames'")
    big = png_from_rgb(3000, 1, b"\x10" * 9000)
    expect_400(lambda: client.score("x", [big]), "larger than the limit")
    # A small PNG whose header claims 30000 x 30000 px: refused for its size, before decoding.
    huge = bytearray(png_from_rgb(1, 1, b"\x10\x20\x30"))
    huge[16:24] = struct.pack(">II", 30000, 30000)
    expect_400(lambda: client.score("x", [bytes(huge)]), "is 30000x30000, larger than the limit of 2048 px")
    # time_linear reads no image: a PNG cut short is checked (its header) but never decoded.
    if abs(client.score("x", [png[:60]], frame_index=0, episode_length=1) - 1.0) > 1e-9:
        fail("an image was decoded for a scorer that reads none")
    jpeg = io.BytesIO()
    PIL.Image.new("RGB", (64, 48), (200, 30, 30)).save(jpeg, "JPEG")
    jpeg = bytearray(jpeg.getvalue())
    if abs(client.score("x", [bytes(jpeg)], frame_index=0, episode_length=1) - 1.0) > 1e-9:
        fail("a JPEG frame was not scored")
    sof = jpeg.index(b"\xff\xc0")  # baseline frame header: length, precision, height, width
    jpeg[sof + 5:sof + 9] = struct.pack(">HH", 30000, 20000)
    expect_400(lambda: client.score("x", [bytes(jpeg)]), "is 20000x30000, larger than the limit")
    # The frame's place in its episode is range-checked, and comes as a pair.
    expect_400(lambda: client.score("x", [png], frame_index=10 ** 6, episode_length=11),
               "frame_index must be a whole number in [0, episode_length) = [0, 11)")
    expect_400(lambda: client.score("x", [png], frame_index=-1, episode_length=11), "[0, episode_length)")
    expect_400(lambda: client.score("x", [png], frame_index=0, episode_length=0), "episode_length must be a whole number")
    expect_400(lambda: client._call("/score", {"instruction": "x", "frames": [b64(png)], "frame_index": 3}),
               "'frame_index' needs 'episode_length'")
    expect_400(lambda: client._call("/score", {"instruction": "x", "frames": [b64(png)], "episode_length": 3}),
               "'episode_length' needs 'frame_index'")
    expect_400(lambda: client.score_batch([items[0]] * 65), "more than the limit of 64")
    # Not JSON, and (found by fuzzing, once a 500) a number beyond double's range.
    for body in (b"{not json", b'{"instruction": "x", "frames": [], "frame_index": 25E2225}'):
        request = urllib.request.Request(client.url + "/score", data=body, headers={"Content-Type": "application/json"})
        try:
            urllib.request.urlopen(request, timeout=10)
            fail(f"the body {body!r} was accepted")
        except urllib.error.HTTPError as e:
            if e.code != 400 or b"not JSON" not in e.read():
                fail(f"{body!r}: HTTP {e.code}")
    # Every 4xx carries a message, also those httplib answers itself (an unknown path).
    expect_json_error(client.url + "/nowhere", None, 404, "no such endpoint")
    if client.health()["status"] != "ok":
        fail("the server stopped serving after bad requests")
    # Latency on loopback (reported, not asserted).
    for n in (1, 28):
        batch = items[:n]
        t0 = time.perf_counter()
        rounds = 20
        for _ in range(rounds):
            client.score_batch(batch)
        dt = (time.perf_counter() - t0) / rounds
        print(f"batch of {n}: {1000 * dt:.2f} ms per request, {n / dt:.0f} frames/s")
    # Sustained load: 8 client threads x 60 requests (batches of 4), then report latency; every
    # answer must be a reward (the in-flight limit, 16, is above the clients).
    latencies, failures = [], []
    lock = threading.Lock()

    def load():
        c = RewardClient(client.url, timeout=30)
        for k in range(60):
            t0 = time.perf_counter()
            try:
                c.score_batch(items[k % 24:k % 24 + 4])
            except Exception as e:  # noqa: BLE001 - every failure is counted
                with lock:
                    failures.append(repr(e))
            with lock:
                latencies.append(time.perf_counter() - t0)

    t0 = time.perf_counter()
    run_concurrently(load, 8)
    wall = time.perf_counter() - t0
    latencies.sort()
    if failures:
        fail(f"{len(failures)} of {len(latencies)} requests failed under load: {failures[:3]}")
    print(f"load: {len(latencies)} requests from 8 threads in {wall:.2f} s, {len(latencies) / wall:.0f} requests/s, "
          f"0 errors, latency p50 {1000 * latencies[len(latencies) // 2]:.2f} ms, "
          f"p99 {1000 * latencies[int(len(latencies) * 0.99)]:.2f} ms")
    print("reward service: ok")
finally:
    server.terminate()
    server.wait(timeout=10)

# A bearer token (from the environment here; --token-file reads a file): every request needs it,
# health included; and more requests in flight than --max-in-flight get 429, never a 5xx.
env = dict(os.environ, DENSEREWARD_SERVICE_TOKEN="s3cret-token")
server = subprocess.Popen([sys.argv[1], "serve", "--scorer", "time_linear", "--port", "0", "--max-in-flight", "1"],
                          stdout=subprocess.PIPE, text=True, env=env)
try:
    line = server.stdout.readline()
    if "(bearer token required)" not in line:
        fail("server did not start with a token: " + line)
    url = line.split()[-4]
    for token in (None, "wrong", "s3cret-toke", "s3cret-token-"):
        try:
            RewardClient(url, token=token).health()
            fail(f"token {token!r} was let in")
        except ServiceError as e:
            if e.status != 401:
                fail(f"token {token!r}: HTTP {e.status}, expected 401")
    authed = RewardClient(url, token="s3cret-token")
    if authed.health()["status"] != "ok" or authed.describe()["auth"] != "bearer":
        fail("the right token was refused")
    statuses = []

    def burst():
        c = RewardClient(url, token="s3cret-token")
        for _ in range(20):
            try:
                c.score_batch(items)
                code = 200
            except ServiceError as e:
                code = e.status
            with lock:
                statuses.append(code)

    run_concurrently(burst, 6)
    if set(statuses) - {200, 429}:
        fail(f"answers under a burst beyond the in-flight limit: {sorted(set(statuses))}")
    print(f"burst beyond --max-in-flight 1: {statuses.count(200)} scored, {statuses.count(429)} answered 429")
    if authed.health()["status"] != "ok":
        fail("the server stopped serving after the burst")
    print("reward service with token and limits: ok")
finally:
    server.terminate()
    server.wait(timeout=10)

# A body over --max-body-bytes gets 413 with a message; a scorer whose value breaks the [0, 1]
# contract (the fixture, told to return 1.5) is that item's error, never a reward of 1.5.
server = subprocess.Popen([sys.argv[1], "--plugin-path", sys.argv[3], "serve", "--scorer", "flaky", "--port", "0",
                           "--max-body-bytes", "4096", "--set", "scorer.value=1.5"],
                          stdout=subprocess.PIPE, text=True)
try:
    line = server.stdout.readline()
    if "serving flaky on http://127.0.0.1:" not in line:
        fail("server did not start: " + line)
    url = line.split()[-1]
    client = RewardClient(url, timeout=10)
    expect_json_error(url + "/score", b"{" + b" " * 8192 + b"}", 413, "larger than the limit of 4096 bytes")
    expect_400(lambda: client.score("x", [png[:60]]), "is a PNG image of 64x64 that cannot be decoded")
    rewards, errors = client.score_batch([RewardClient.item("x", [png], frame_index=i, episode_length=4) for i in range(2)])
    if rewards != [None, None] or "returned 1.5, outside [0, 1]" not in errors[0] or "odd frame" not in errors[1]:
        fail(f"a reward outside [0, 1] was passed on: {rewards} {errors}")
    print("reward service limits and the [0, 1] contract: ok")
finally:
    server.terminate()
    server.wait(timeout=10)

# Attacks. A decoding scorer (the fixture) with small budgets: JSON nested 50,000 deep is a 400; a
# request whose PNGs (12 KB each) decode to more pixels than --max-request-pixels is a 413 before
# anything is decoded; slow senders and idle sockets are cut (408) while /health answers within a
# second; a flood gets 200 or 429 with Retry-After, never a reset.
server = subprocess.Popen([sys.argv[1], "--plugin-path", sys.argv[3], "serve", "--scorer", "flaky", "--port", "0",
                           "--max-request-pixels", "5000000", "--max-pixels-in-flight", "5000000",
                           "--request-timeout", "2", "--max-waiting", "8", "--max-connections", "48",
                           "--max-in-flight", "4"], stdout=subprocess.PIPE, text=True)
try:
    line = server.stdout.readline()
    url = line.split()[-1]
    host, port = url[len("http://"):].split(":")
    port = int(port)
    client = RewardClient(url, timeout=10)
    expect_json_error(url + "/score", b"[" * 50000 + b"]" * 50000, 400, "deeper than the limit of 32 levels")
    bomb = io.BytesIO()
    PIL.Image.new("RGB", (2048, 2048), (40, 40, 40)).save(bomb, "PNG")
    bomb = bomb.getvalue()
    if len(bomb) > 20000:
        fail(f"the 2048 x 2048 PNG is {len(bomb)} bytes")
    if abs(client.score("x", [bomb], frame_index=0, episode_length=2) - 0.5) > 1e-9:
        fail("one 2048 x 2048 frame, within the budget, was not scored")
    expect_json_error(url + "/score", json.dumps({"instruction": "x", "frames": [b64(bomb)] * 3}).encode(), 413,
                      "decode to 12582912 pixels, more than the limit of 5000000 per request")

    def health_seconds():
        t0 = time.perf_counter()
        if RewardClient(url, timeout=10).health()["status"] != "ok":
            fail("health")
        return time.perf_counter() - t0

    # Slow senders: headers, then one byte of the body every 0.3 s.
    slow = []
    for _ in range(16):
        s_ = socket.create_connection((host, port))
        s_.sendall(b"POST /score HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 100000\r\n\r\n")
        slow.append(s_)
    stop = threading.Event()

    def dribble():
        while not stop.is_set():
            for s_ in slow:
                try:
                    s_.send(b" ")
                except OSError:
                    pass
            time.sleep(0.3)

    dribbler = threading.Thread(target=dribble)
    dribbler.start()
    worst = max(health_seconds() for _ in range(10) if not time.sleep(0.25))
    time.sleep(2.5)
    stop.set()
    dribbler.join()
    answers = []
    for s_ in slow:
        s_.settimeout(5)
        try:
            answers.append(s_.recv(4096))
        except OSError as e:
            answers.append(repr(e).encode())
        s_.close()
    if worst > 1.0:
        fail(f"/health took {worst:.2f} s while 16 clients sent slowly")
    cut = [a for a in answers if a.startswith(b"HTTP/1.1 408")]
    if len(cut) != len(slow):
        fail(f"{len(slow) - len(cut)} of {len(slow)} slow senders were not cut with 408: {[a for a in answers if a not in cut][:3]}")
    print(f"16 slow senders: /health within {worst:.3f} s, all cut with 408 ({cut[0].split(b'{')[-1][:80]!r})")
    # Idle sockets: 60 connections that send nothing (more than --max-connections: 12 wait to be served).
    idle = [socket.create_connection((host, port)) for _ in range(60)]
    time.sleep(0.2)
    worst = max(health_seconds() for _ in range(5))
    for s_ in idle:
        s_.close()
    if worst > 1.0:
        fail(f"/health took {worst:.2f} s beside 60 idle sockets")
    print(f"60 idle sockets: /health within {worst:.3f} s")
    # A flood: 150 clients at once, each a batch of 4 small frames.
    statuses, retry_after = [], []
    small = [RewardClient.item("x", [png], frame_index=0, episode_length=2)] * 4

    def flood_one():
        body = json.dumps({"items": small}).encode()
        request = urllib.request.Request(url + "/score_batch", data=body, headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(request, timeout=30) as r:
                code = r.status
        except urllib.error.HTTPError as e:
            code = e.code
            if code == 429:
                retry_after.append(e.headers.get("Retry-After"))
        except OSError as e:
            code = repr(e)
        with lock:
            statuses.append(code)

    run_concurrently(flood_one, 150)
    if set(statuses) - {200, 429} or any(r != "1" for r in retry_after):
        fail(f"a flood of 150 got other answers than 200 and 429 (with Retry-After): "
             f"{[x for x in statuses if x not in (200, 429)][:3]} {set(retry_after)}")
    print(f"a flood of 150 clients: {statuses.count(200)} scored, {statuses.count(429)} answered 429 with Retry-After")
    if health_seconds() > 1.0:
        fail("/health slow after the attacks")
    print("reward service under attack: ok")
finally:
    server.terminate()
    server.wait(timeout=10)

# Option ranges, and a bind beyond loopback without a token.
for args, text in ((["--max-image-side", "-1"], "--max-image-side must be at least 1 (is -1)"),
                   (["--max-batch", "-5"], "--max-batch must be at least 1 (is -5)"),
                   (["--max-waiting", "200"], "--max-waiting must be below --max-connections"),
                   (["--request-timeout", "0"], "--request-timeout must be in [0.1, 3600]"),
                   (["--host", "0.0.0.0"], "serves beyond this machine without a token: give --token-file")):
    r = subprocess.run([sys.argv[1], "serve", "--scorer", "time_linear", "--port", "0"] + args,
                       capture_output=True, text=True, timeout=30)
    if r.returncode == 0 or text not in r.stderr:
        fail(f"serve {' '.join(args)}: exit {r.returncode}, {r.stderr.strip()!r}; expected {text!r}")
print("serve option ranges and the non-loopback refusal: ok")
