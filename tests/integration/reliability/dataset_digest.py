#!/usr/bin/env python3
"""Digests of a dataset's episodes, read with h5py: one line per episode with its index, seed,
mode, instruction, events and a SHA-256 of every array (labels, states, actions, camera frames).

  dataset_digest.py DIR               print the lines
  dataset_digest.py DIR_A DIR_B       exit 1 unless both datasets hold the same episodes
"""
import hashlib
import json
import os
import sys

import h5py


def arrays(group, prefix=""):
    for name in sorted(group):
        item = group[name]
        if isinstance(item, h5py.Group):
            yield from arrays(item, prefix + name + "/")
        else:
            yield prefix + name, item[()]


def text(value):
    """A string attribute: str (variable-length UTF-8) or bytes (the fixed-length strings of files
    written before 2026-12-21)."""
    return value.decode() if isinstance(value, bytes) else value


def events_text(raw):
    """The events attribute by content: each event's type, frame, time to 6 significant digits
    (what the first writer stored) and detail, whatever the JSON's spacing or number format."""
    return json.dumps([[e["type"], int(e["frame"]), f'{float(e["time"]):.6g}', e["detail"]] for e in json.loads(raw)])


def digest(directory):
    shards = sorted(f for f in os.listdir(directory) if f.startswith("data_") and f.endswith(".hdf5"))
    if not shards:
        sys.exit(f"{directory}: no data_*.hdf5 shards")
    lines = {}
    for shard in shards:
        with h5py.File(os.path.join(directory, shard)) as f:
            for name in f["data"]:
                g = f["data"][name]
                h = hashlib.sha256()
                for key, value in arrays(g):
                    h.update(key.encode())
                    h.update(value.tobytes())
                a = g.attrs
                index = int(name.split("_")[1])
                if index in lines:
                    sys.exit(f"{directory}: {name} appears twice")
                lines[index] = (f"{name} seed={int(a['seed'])} mode={text(a['failure_mode'])} "
                                f"frames={int(a['num_samples'])} instruction={text(a['instruction'])!r} "
                                f"events={events_text(text(a['events']))} sha256={h.hexdigest()[:16]}")
    return [lines[k] for k in sorted(lines)]


if len(sys.argv) == 2:
    print("\n".join(digest(sys.argv[1])))
elif len(sys.argv) == 3:
    a, b = digest(sys.argv[1]), digest(sys.argv[2])
    if a != b:
        print(f"{sys.argv[1]} and {sys.argv[2]} differ:")
        for x, y in zip(a, b):
            if x != y:
                print("  " + x + "\n  " + y)
        if len(a) != len(b):
            print(f"  {len(a)} vs {len(b)} episodes")
        sys.exit(1)
    print(f"same {len(a)} episodes")
else:
    sys.exit(__doc__)
