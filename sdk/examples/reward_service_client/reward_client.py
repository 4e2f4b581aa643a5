#!/usr/bin/env python3
"""A client of the DenseReward reward service, Python standard library only.

Start a server:   densereward serve --scorer time_linear --port 8000
Score frames:     python3 reward_client.py http://127.0.0.1:8000 "put the lemon in the bowl" a.png b.png c.png
In an RL loop:    client = RewardClient("http://127.0.0.1:8000")
                  client.score_batch([{"instruction": text, "frames": [png_bytes, ...]} for ...])
Frames are PNG or JPEG bytes, history first and the current frame last. `png_from_rgb` encodes raw
RGB rows when no image library is at hand."""
import base64
import json
import struct
import sys
import urllib.error
import urllib.request
import zlib


def png_from_rgb(width, height, rgb):
    """PNG bytes of an 8-bit RGB image given as bytes, row by row, top row first."""
    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)
    rows = b"".join(b"\x00" + rgb[y * width * 3:(y + 1) * width * 3] for y in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


class ServiceError(Exception):
    def __init__(self, status, message):
        super().__init__(f"HTTP {status}: {message}")
        self.status = status
        self.message = message


class RewardClient:
    def __init__(self, url, timeout=30.0, token=None):
        """token: the service's bearer token (`serve --token-file`), or None."""
        self.url = url.rstrip("/")
        self.timeout = timeout
        self.token = token

    def _call(self, path, body=None):
        data = None if body is None else json.dumps(body).encode()
        headers = {"Content-Type": "application/json"}
        if self.token:
            headers["Authorization"] = "Bearer " + self.token
        request = urllib.request.Request(self.url + path, data=data, headers=headers)
        try:
            with urllib.request.urlopen(request, timeout=self.timeout) as response:
                return json.loads(response.read())
        except urllib.error.HTTPError as e:
            try:
                message = json.loads(e.read()).get("error", "")
            except ValueError:
                message = e.reason
            raise ServiceError(e.code, message) from None

    @staticmethod
    def item(instruction, frames, frame_index=None, episode_length=None):
        out = {"instruction": instruction, "frames": [base64.b64encode(f).decode() for f in frames]}
        if frame_index is not None:
            out["frame_index"] = frame_index
        if episode_length is not None:
            out["episode_length"] = episode_length
        return out

    def health(self):
        return self._call("/health")

    def describe(self):
        return self._call("/describe")

    def score(self, instruction, frames, **kwargs):
        return self._call("/score", self.item(instruction, frames, **kwargs))["reward"]

    def score_batch(self, items):
        """items: dicts from RewardClient.item(...). Returns (rewards, errors), None where a frame failed."""
        answer = self._call("/score_batch", {"items": items})
        return answer["rewards"], answer["errors"]


def main():
    if len(sys.argv) < 4:
        print(__doc__)
        return 2
    client = RewardClient(sys.argv[1])
    frames = [open(p, "rb").read() for p in sys.argv[3:]]
    print(f"{client.score(sys.argv[2], frames):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
