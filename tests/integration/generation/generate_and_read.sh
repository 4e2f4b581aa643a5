#!/usr/bin/env bash
# `densereward generate` end to end, the dataset read back by h5py, `inspect`, and bad outputs.
# Usage: generate_and_read.sh DENSEREWARD_BINARY CONFIG WORK_DIR
set -euo pipefail
cli=$1 config=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
"$cli" generate "$config" --episodes 3 --episodes-per-shard 2 --out "$work/ds" --seed 1 > "$work/log.txt" 2>&1 \
  || { cat "$work/log.txt"; exit 1; }
grep -q "wrote 3 episodes" "$work/log.txt"
ls "$work/ds/data_000.hdf5" "$work/ds/data_001.hdf5" > /dev/null  # two shards of at most 2
/usr/bin/python3 "$(dirname "$0")/read_dataset.py" "$work/ds" 3
"$cli" inspect "$work/ds" | grep -q "| data_001.hdf5 | 1 |"
# Checksums: verify passes; flipped bytes in a shard and a truncated shard are named, not a crash.
"$cli" verify "$work/ds" | grep -q "| 2 | 3 | 3 | 0 | 0 | 0 |"
cp -r "$work/ds" "$work/flipped" && cp -r "$work/ds" "$work/truncated"
/usr/bin/python3 -c "
import os, sys
p = sys.argv[1]; n = os.path.getsize(p)
with open(p, 'r+b') as f:
    f.seek(n // 2); b = f.read(64); f.seek(n // 2); f.write(bytes(x ^ 0xFF for x in b))
" "$work/flipped/data_000.hdf5"
truncate -s 100000 "$work/truncated/data_001.hdf5"
set +e
"$cli" verify "$work/flipped" > "$work/verify1.txt" 2>&1; rc1=$?
"$cli" verify "$work/truncated" > "$work/verify2.txt" 2>&1; rc2=$?
set -e
[ "$rc1" = 1 ] && grep -Eq "^corrupt: data_000.hdf5 demo_[01]: (checksum mismatch|unreadable|damaged)" "$work/verify1.txt" \
  || { cat "$work/verify1.txt"; echo "flipped bytes not found"; exit 1; }
[ "$rc2" = 1 ] && grep -q "^corrupt: data_001.hdf5: unreadable shard" "$work/verify2.txt" \
  && grep -q "^missing: demo_2: accepted in journal.jsonl but in no shard" "$work/verify2.txt" \
  || { cat "$work/verify2.txt"; echo "truncated shard not found"; exit 1; }
grep -Eq "^corrupt: data_001.hdf5: unreadable shard: truncated: 100000 of [0-9]+ bytes" "$work/verify2.txt" \
  || { cat "$work/verify2.txt"; echo "the truncation is not named"; exit 1; }
# inspect lists the shard it cannot read, says why, and fails.
set +e
"$cli" inspect "$work/truncated" > "$work/inspect2.txt" 2>&1; rc3=$?
set -e
[ "$rc3" = 1 ] && grep -Eq "^\| data_001.hdf5 \| unreadable: truncated: 100000 of [0-9]+ bytes" "$work/inspect2.txt" \
  && grep -q "error: 1 of 2 shards of '$work/truncated' cannot be read" "$work/inspect2.txt" \
  || { cat "$work/inspect2.txt"; echo "inspect: expected exit 1 naming the truncated shard, got $rc3"; exit 1; }
# The CLI's evaluation and export on the generated dataset.
"$cli" eval "$work/ds" --scorer oracle --out "$work/eval_oracle" > "$work/eval.txt"
grep -q "| oracle | mujoco | 0.000 |" "$work/eval.txt" || { cat "$work/eval.txt"; exit 1; }
ls "$work/eval_oracle/eval.csv" "$work/eval_oracle/eval.json" "$work/eval_oracle/plots/demo_0.png" > /dev/null
"$cli" export swift "$work/ds" --history 2 --every 10 --out "$work/swift/train.jsonl" \
  | grep -q "samples of 3 episodes (split all) to .*train.jsonl .*the reward-model contract to .*train.contract.json"
/usr/bin/python3 -c "
import json, os, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
contract = json.load(open(sys.argv[1].replace('.jsonl', '.contract.json')))
assert rows, 'no samples'
for r in rows:
    assert set(r) == {'messages', 'images'}, r.keys()
    roles = [m['role'] for m in r['messages']]
    assert roles == ['system', 'user', 'assistant'], roles
    assert r['messages'][1]['content'].count('<image>') == len(r['images']) == 3
    assert all(os.path.exists(p) for p in r['images'])
    float(r['messages'][2]['content'])
    assert r['messages'][0]['content'] == contract['system_prompt']
    assert r['messages'][1]['content'] == '<image>' * 3 + contract['user_text'].replace('{instruction}', r['messages'][1]['content'].split('Task: ')[1].split('. Output')[0])
contract_keys = {'format', 'system_prompt', 'history', 'history_stride_s', 'image_encoding', 'jpeg_quality', 'image_size', 'camera'}
assert contract_keys <= set(contract) and contract['history'] == 2 and contract['image_size'] == [224, 224], contract
print('swift export: ok,', len(rows), 'samples')
" "$work/swift/train.jsonl"
# The openai_vlm scorer given the export's contract sends what the fine-tuned model was trained
# on: for every frame, the JSONL sample's system prompt, its user text and the bytes of its image
# files (a stand-in server logs the requests).
"$cli" export swift "$work/ds" --history 2 --out "$work/swift_all/all.jsonl" > /dev/null
/usr/bin/python3 "$(dirname "$0")/../../fixtures/servers/fake_openai_server.py" --log "$work/requests.jsonl" > "$work/port.txt" &
server=$!
trap 'kill $server 2> /dev/null || true' EXIT
for _ in $(seq 50); do [ -s "$work/port.txt" ] && break; sleep 0.1; done
"$cli" eval "$work/ds" --scorer openai_vlm --set "scorer.url=http://127.0.0.1:$(cat "$work/port.txt")/v1" \
  --set "scorer.contract=$work/swift_all/all.contract.json" --out "$work/eval_vlm" > "$work/eval_vlm.txt" 2>&1 \
  || { cat "$work/eval_vlm.txt"; exit 1; }
kill $server
/usr/bin/python3 -c "
import base64, collections, json, sys
samples = collections.Counter()
for line in open(sys.argv[1]):
    s = json.loads(line)
    images = tuple(open(p, 'rb').read() for p in s['images'])
    samples[(s['messages'][0]['content'], s['messages'][1]['content'].replace('<image>', ''), images)] += 1
sent = collections.Counter()
for line in open(sys.argv[2]):
    system, user = json.loads(line)['body']['messages']
    parts = user['content']
    images = tuple(base64.b64decode(p['image_url']['url'].split(',', 1)[1]) for p in parts if p['type'] == 'image_url')
    sent[(system['content'], parts[-1]['text'], images)] += 1
assert sum(sent.values()) == sum(samples.values()), (sum(sent.values()), sum(samples.values()))
assert sent == samples, 'requests differ from the exported samples, e.g. ' + str(next(iter(sent - samples))[1])
print('openai_vlm with the contract: all', sum(sent.values()), 'requests are the exported samples')
" "$work/swift_all/all.jsonl" "$work/requests.jsonl"
set +e
"$cli" eval "$work" --scorer oracle > "$work/eval_bad.txt" 2>&1; rc=$?
set -e
[ "$rc" = 2 ] && grep -q "is not a DenseReward dataset" "$work/eval_bad.txt" || { cat "$work/eval_bad.txt"; exit 1; }
# Not a dataset: exit 2 with a message.
set +e
"$cli" inspect "$work" > "$work/inspect.txt" 2>&1; rc=$?
set -e
[ "$rc" = 2 ] && grep -q "is not a DenseReward dataset" "$work/inspect.txt"
# An output directory that cannot be made: exit 1, clear message.
set +e
"$cli" generate "$config" --episodes 1 --out /proc/densereward_cannot_write > "$work/bad.txt" 2>&1; rc=$?
set -e
[ "$rc" = 1 ] && grep -q "cannot create output directory '/proc/densereward_cannot_write'" "$work/bad.txt"
# A write error in the middle of a run (the second shard's file name is taken by a directory):
# exit 1 naming the file, and the first shard's episodes stay readable.
mkdir -p "$work/partial/data_001.hdf5"
set +e
"$cli" generate "$config" --episodes 3 --episodes-per-shard 2 --no-previews --out "$work/partial" > "$work/partial.txt" 2>&1; rc=$?
set -e
[ "$rc" = 1 ] || { cat "$work/partial.txt"; echo "expected exit 1, got $rc"; exit 1; }
grep -q "cannot create dataset file '.*data_001.hdf5'" "$work/partial.txt" || { cat "$work/partial.txt"; exit 1; }
/usr/bin/python3 -c "import h5py,sys; f=h5py.File(sys.argv[1]); n=len(f['data']); assert n == 2, n; print('first shard intact:', n, 'episodes')" "$work/partial/data_000.hdf5"
# Weights that sum to zero: a config error.
set +e
"$cli" generate "$config" --episodes 1 --out "$work/zero" --set 'modes=[{plugin: success, weight: 0}]' > "$work/zero.txt" 2>&1; rc=$?
set -e
[ "$rc" = 2 ] && grep -q "the weights of 'modes' sum to zero" "$work/zero.txt" || { cat "$work/zero.txt"; exit 1; }
# A mode that can never be accepted is stopped with its most common rejection; the other mode
# still gets its episode, and the run exits 1.
set +e
"$cli" generate "$config" --episodes-per-mode 1 --max-attempts 2 --no-previews --out "$work/stuck" \
  --set 'modes=[{plugin: success}, {plugin: miss, offset_min: 0.0, offset_max: 0.0}]' > "$work/stuck.txt" 2>&1; rc=$?
set -e
[ "$rc" = 1 ] || { cat "$work/stuck.txt"; echo "expected exit 1, got $rc"; exit 1; }
grep -q "mode 'miss' stopped: episode slot 1 was rejected 2 times; most common rejection: 'gripper closed on the object'" "$work/stuck.txt" \
  || { cat "$work/stuck.txt"; exit 1; }
grep -q "| mujoco | success | 1 |" "$work/stuck/stats.md" || { cat "$work/stuck/stats.md"; exit 1; }
echo "generate_and_read: ok"
