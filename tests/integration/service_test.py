#!/usr/bin/python3
"""The reward service against a live server on loopback, through the stdlib example client:
scores one and a batch of 28, refuses bad requests with 400 and keeps serving, reports latency.
Usage: service_test.py DENSEREWARD_BINARY CLIENT_DIR"""
import subprocess
import sys
import time
import urllib.error
import urllib.request

sys.path.insert(0, sys.argv[2])
from reward_client import RewardClient, ServiceError, png_from_rgb  # noqa: E402


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def expect_400(call, text):
    try:
        call()
    except ServiceError as e:
        if e.status != 400 or text not in e.message:
            fail(f"expected 400 with '{text}', got {e.status} '{e.message}'")
        return
    fail(f"expected 400 with '{text}', got success")


server = subprocess.Popen([sys.argv[1], "serve", "--scorer", "time_linear", "--port", "0", "--max-batch", "64"],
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
    expect_400(lambda: client.score_batch([items[0]] * 65), "more than the limit of 64")
    request = urllib.request.Request(client.url + "/score", data=b"{not json", headers={"Content-Type": "application/json"})
    try:
        urllib.request.urlopen(request, timeout=10)
        fail("a body that is not JSON was accepted")
    except urllib.error.HTTPError as e:
        if e.code != 400 or b"not JSON" not in e.read():
            fail(f"not JSON: HTTP {e.code}")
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
    print("reward service: ok")
finally:
    server.terminate()
    server.wait(timeout=10)
