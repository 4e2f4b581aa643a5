#!/usr/bin/env bash
# `densereward label` on demonstrations robosuite recorded itself (the fixture's 20 Lift and 20
# PickPlaceCan demos, record_robosuite_demos.sh), as if recorded on another machine (every asset path elsewhere, found
# again with --assets): every demo labelled, frame for frame; the tracker's first contact and lift-off
# within 2 frames of what robosuite's own simulation shows; the tracker's success agreeing with
# robosuite's on >= 95% of demos; both cameras drawn; the dataset read by `inspect` and `eval`. Bad
# input: a demo without model_file, states of the wrong width, an asset found nowhere, an object the
# model lacks, an --out that holds a dataset; each named, the other demos labelled, nothing lost.
# Usage: label_robosuite.sh DENSEREWARD_BINARY SOURCE_DIR DEMOS_FILE ASSETS_FILE WORK_DIR
set -euo pipefail
cli=$1 src=$2 demos=$(cat "$3")/lift assets=$(cat "$4") work=$5
rm -rf "$work" && mkdir -p "$work"
python=$(bash "$src/scripts/python_env.sh" robosuite)

# The recording machine's paths moved away: only --assets finds them.
move() {  # SOURCE TARGET
  "$python" - "$1" "$2" <<'EOF'
import shutil, sys
import h5py
shutil.copy(sys.argv[1], sys.argv[2])
with h5py.File(sys.argv[2], "r+") as f:
    for demo in f["data"].values():
        xml = demo.attrs["model_file"]
        at = xml.index("robosuite/models/assets/")
        prefix = xml[xml.rindex('"', 0, at) + 1:at]
        demo.attrs["model_file"] = xml.replace(prefix, "/recording/machine/site-packages/")
EOF
}
first_two() {  # SOURCE TARGET: a copy with demo_1 and demo_2 only
  "$python" - "$1" "$2" <<'EOF'
import shutil, sys
import h5py
shutil.copy(sys.argv[1], sys.argv[2])
with h5py.File(sys.argv[2], "r+") as f:
    for name in list(f["data"]):
        if name not in ("demo_1", "demo_2"):
            del f["data"][name]
EOF
}
move "$demos/demo.hdf5" "$work/moved.hdf5"
# The shipped config's cameras at 64 px: the test checks that both are drawn, not their 224 px
# (rendering is most of labelling's time; bench --label measures it at the config's size).
sed -e 's/width: 224, height: 224/width: 64, height: 64/' "$src/configs/label_robosuite.yaml" > "$work/label_small.yaml"
grep -q "width: 64, height: 64" "$work/label_small.yaml" || { echo "configs/label_robosuite.yaml has no 224 px camera to shrink"; exit 1; }
# Lift with both cameras; PickPlaceCan (20 demos of 150-370 frames) without images, to keep the
# test short: its labels are the same either way.
for env in lift pickplacecan; do
  images=""
  if [ $env = lift ]; then cp "$work/moved.hdf5" "$work/moved_$env.hdf5"; else
    images=--no-images; move "$(dirname "$demos")/$env/demo.hdf5" "$work/moved_$env.hdf5"; fi
  "$cli" label "$work/moved_$env.hdf5" --out "$work/ds_$env" --config "$work/label_small.yaml" --assets "$assets" $images \
    > "$work/label_$env.txt" 2>&1 || { cat "$work/label_$env.txt"; exit 1; }
  grep -q "labelled 20 demonstrations" "$work/label_$env.txt" || { cat "$work/label_$env.txt"; exit 1; }
  "$python" - "$work/ds_$env" "$(dirname "$demos")/$env" "$images" <<'EOF'
import json, sys
import h5py
import numpy as np
ds, demos, no_images = sys.argv[1], sys.argv[2], sys.argv[3] == "--no-images"
report = {e["demo"]: e for e in json.load(open(ds + "/label_report.json"))}
text = lambda v: v.decode() if isinstance(v, bytes) else str(v)
agree, contact_ok, lift_ok = 0, 0, 0
with h5py.File(demos + "/demo.hdf5", "r") as src, h5py.File(demos + "/reference.hdf5", "r") as ref, \
        h5py.File(ds + "/data_000.hdf5", "r") as out:
    for name in src["data"]:
        entry = report[name]
        assert "error" not in entry, entry
        demo = out["data"][entry["dataset_demo"]]
        T = src["data"][name]["states"].shape[0]
        assert demo.attrs["num_samples"] == T, (name, demo.attrs["num_samples"], T)
        assert text(demo.attrs["source"]) == "robosuite"
        # The demo's own actions, as recorded, and what they mean (the file's env_info).
        assert np.array_equal(demo["actions_source"][:], src["data"][name]["actions"][:]), name
        assert text(demo.attrs["actions_source_info"]) == text(src["data"].attrs["env_info"]), name
        events = {}
        for e in json.loads(text(demo.attrs["events"])):
            events.setdefault(e["type"], e["frame"])
        r = ref[name]
        first_contact = int(np.argmax(r["finger_contact"][:]))
        # The object leaves its support for good the frame after its last contact with it (while
        # the hand closes, robosuite's soft contacts press it 1 cm into the table and lose the
        # contact now and then: the first frame without one is not the lift).
        first_off = int(np.nonzero(r["object_on_table"][:])[0][-1]) + 1
        contact_ok += abs(events.get("contact", -99) - first_contact) <= 2
        lift_ok += abs(events.get("lift_off", -99) - first_off) <= 2
        agree += bool(entry["success"]) == bool(r["success"][-1])
        rewards = demo["rewards"][:]
        assert rewards[0] < 0.05 and rewards.max() > rewards[0], (name, rewards[0], rewards.max())
        for cam in ([] if no_images else ["exterior", "wrist"]):
            images = demo["obs"][cam + "_image"]
            assert images.shape[0] == T and images.shape[1:] == (64, 64, 3), images.shape
            assert images[T // 2].std() > 10, f"{name}: a flat {cam} image"
n = len(report)
print(f"{demos}: {n} demos: contact within 2 frames {contact_ok}, lift-off within 2 frames {lift_ok}, success agrees {agree}")
assert n == 20 and contact_ok == n and lift_ok == n and agree >= 0.95 * n
EOF
done
"$cli" inspect "$work/ds_lift" > "$work/inspect.txt" 2>&1 || { cat "$work/inspect.txt"; exit 1; }
"$cli" eval "$work/ds_lift" --scorer time_linear --out "$work/eval" > "$work/eval.txt" 2>&1 || { cat "$work/eval.txt"; exit 1; }
grep -q "robosuite" "$work/eval/eval.md" || { cat "$work/eval/eval.md"; echo "eval has no robosuite source"; exit 1; }

# Bad input, each named; the good demos are still labelled.
"$python" - "$work/moved.hdf5" "$work" <<'EOF'
import shutil, sys
import h5py
src, work = sys.argv[1], sys.argv[2]
shutil.copy(src, work + "/bad.hdf5")
with h5py.File(work + "/bad.hdf5", "r+") as f:
    del f["data/demo_1"].attrs["model_file"]          # no model_file (the first demo: the others still go)
    states = f["data/demo_3/states"][:]
    del f["data/demo_3/states"]
    f["data/demo_3"].create_dataset("states", data=states[:, :-1])  # one column short
    xml = f["data/demo_4"].attrs["model_file"]
    f["data/demo_4"].attrs["model_file"] = xml.replace("cube_main", "cube_main_renamed")  # the object not where named
EOF
set +e
"$cli" label "$work/bad.hdf5" --out "$work/bad_ds" --assets "$assets" --no-images > "$work/bad.txt" 2>&1
rc=$?
set -e
[ "$rc" = 1 ] || { cat "$work/bad.txt"; echo "a file with bad demos exited $rc, not 1"; exit 1; }
for want in "data/demo_1 has no model_file attribute" \
            "demo_3: its states have 31 columns but its model has 1 + nq + nv = 32" \
            "demo_4: its model has no body named 'cube_main'" \
            "labelled 17 demonstrations"; do
  grep -qF "$want" "$work/bad.txt" "$work/bad_ds/label_report.md" || { cat "$work/bad.txt"; echo "missing: $want"; exit 1; }
done
# An asset found nowhere (no --assets): every demo names the first missing file; no dataset is written.
set +e
"$cli" label "$work/moved.hdf5" --out "$work/no_assets" --no-images > "$work/no_assets.txt" 2>&1
rc=$?
set -e
[ "$rc" = 1 ] && grep -q "names '/recording/machine/site-packages/robosuite/models/assets/.*', which is not here (give robosuite's models/assets folder with --assets)" "$work/no_assets.txt" \
  && [ ! -e "$work/no_assets/data_000.hdf5" ] || { cat "$work/no_assets.txt"; echo "missing assets not refused (rc $rc)"; exit 1; }
# An --out holding a dataset: refused, the dataset untouched.
before=$(sha256sum "$work/ds_lift/data_000.hdf5")
set +e
"$cli" label "$work/moved.hdf5" --out "$work/ds_lift" --no-images > "$work/again.txt" 2>&1
rc=$?
set -e
[ "$rc" = 2 ] && grep -q "already holds a dataset" "$work/again.txt" && [ "$(sha256sum "$work/ds_lift/data_000.hdf5")" = "$before" ] \
  || { cat "$work/again.txt"; echo "an --out holding a dataset was not refused (rc $rc)"; exit 1; }
# bench --label: both runs timed in one, on small images (2 demos against one generated episode).
first_two "$work/moved.hdf5" "$work/two.hdf5"
"$cli" bench "$src/configs/default.yaml" --label "$work/two.hdf5" --label-config "$work/label_small.yaml" --label-assets "$assets" \
  --episodes-per-mode 1 --set cameras.0.width=64 --set cameras.0.height=64 --set cameras.1.width=64 \
  --set cameras.1.height=64 --out "$work/bench" > "$work/bench.txt" 2>&1 || { cat "$work/bench.txt"; exit 1; }
"$python" - "$work/bench/bench_label.json" <<'EOF'
import json, math, sys
r = json.load(open(sys.argv[1]))
for k in ("generate", "label"):
    assert r[k]["frames"] > 0 and r[k]["renders"] > 0 and r[k]["frames_per_second"] > 0, (k, r[k])
assert r["label"]["renders"] == 2 * r["label"]["frames"], r["label"]  # two cameras, every frame
assert math.isfinite(r["label_over_generate_frames"]) and r["label_over_generate_frames"] > 0
EOF
# Branches: two PickPlaceCan demos branched before their first touch into miss, collision and
# smooth on MuJoCo (64 px images). Each accepted branch keeps its demo's frames up to the branch
# frame (states, progress, images), shows its failure after it, and falls on its demo's side of
# the train/valid split.
first_two "$work/moved_pickplacecan.hdf5" "$work/two_can.hdf5"
"$cli" label "$work/two_can.hdf5" --out "$work/branches" --config "$work/label_small.yaml" --assets "$assets" \
  --branch miss,collision,smooth --branch-tries 2 > "$work/branches.txt" 2>&1 || { cat "$work/branches.txt"; exit 1; }
"$python" - "$work/branches" <<'EOF'
import json, sys
import h5py
import numpy as np
ds = sys.argv[1]
report = json.load(open(ds + "/label_report.json"))
text = lambda v: v.decode() if isinstance(v, bytes) else str(v)
failure = {"miss": "missed_grasp", "collision": "collision"}
accepted = {}
with h5py.File(ds + "/data_000.hdf5", "r") as f:
    side = {text(d): m for m in ("train", "valid") for d in f["mask"][m][:]}
    for entry in report:
        parent = f["data"][entry["dataset_demo"]]
        assert "branch_frame" not in parent.attrs
        for b in entry["branches"]:
            if not b["accepted"]:
                continue
            accepted[b["mode"]] = accepted.get(b["mode"], 0) + 1
            g = f["data"][b["dataset_demo"]]
            k = int(g.attrs["branch_frame"])
            assert k == b["frame"] and text(g.attrs["branch_of"]) == entry["dataset_demo"], (b, dict(g.attrs))
            assert text(g.attrs["failure_mode"]) == b["mode"] and text(g.attrs["source"]) == "robosuite"
            assert g.attrs["num_samples"] > k + 10
            assert "actions_source" not in g and "actions_source" in parent  # the branch's actions are not the demo's
            for key in ("obs/robot0_joint_pos", "obs/object_pos", "progress"):
                assert np.array_equal(g[key][: k + 1], parent[key][: k + 1]), (b, key)
            for cam in ("exterior", "wrist"):
                diff = np.abs(g["obs"][cam + "_image"][: k + 1].astype(int) - parent["obs"][cam + "_image"][: k + 1])
                assert diff.mean() < 1.0, (b, cam, diff.mean())
            assert abs(g["progress"][k + 1] - g["progress"][k]) < 0.03, (b, g["progress"][k : k + 2])
            events = json.loads(text(g.attrs["events"]))
            if b["mode"] in failure:
                first = [e["frame"] for e in events if e["type"] == failure[b["mode"]]]
                assert first and first[0] > k, (b, events)
            assert side[b["dataset_demo"]] == side[entry["dataset_demo"]], b
            assert b["dataset_demo"] in {text(d) for d in f["mask"][b["mode"]][:]}
print("branches accepted:", accepted)
assert accepted.get("miss") == 2 and sum(accepted.values()) >= 4, accepted
EOF
grep -q "## Branches" "$work/branches/label_report.md" || { cat "$work/branches/label_report.md"; exit 1; }
# The HTML report reads the labelled dataset: its acceptance per mode is the demos' and the branches'.
"$cli" report "$work/branches" --out "$work/branch_report" > "$work/branch_report.txt" 2>&1 \
  || { cat "$work/branch_report.txt"; echo "report refused a labelled dataset"; exit 1; }
grep -q "demos (success)" "$work/branch_report/index.html" && grep -q "Acceptance per mode (robosuite" "$work/branch_report/index.html" \
  || { echo "the report has no acceptance row for the demos"; exit 1; }
# Bad branching, each named: a mode the config lacks (refused before anything is written); a
# frame past the first touch (every demo still labelled, none branched: exit 1); Lift (no container).
set +e
"$cli" label "$work/two_can.hdf5" --out "$work/no_mode" --assets "$assets" --no-images --branch nosuch > "$work/no_mode.txt" 2>&1
rc_mode=$?
"$cli" label "$work/two_can.hdf5" --out "$work/late" --assets "$assets" --no-images --branch miss --branch-frame 150 \
  > "$work/late.txt" 2>&1
rc_late=$?
"$cli" label "$work/two.hdf5" --out "$work/lift_branch" --assets "$assets" --no-images --branch miss > "$work/lift_branch.txt" 2>&1
rc_lift=$?
set -e
[ "$rc_mode" = 2 ] && grep -q "label: --branch nosuch: .*label_robosuite.yaml has no such mode in modes: (it has miss, collision" \
  "$work/no_mode.txt" && [ ! -e "$work/no_mode" ] || { cat "$work/no_mode.txt"; echo "an unknown mode was not refused"; exit 1; }
[ "$rc_late" = 1 ] && grep -q "labelled 2 demonstrations" "$work/late.txt" && [ -e "$work/late/data_000.hdf5" ] \
  && grep -q "frame 150 cannot start a branch: a branch starts at frames 0\.\." "$work/late/label_report.md" \
  || { cat "$work/late.txt"; echo "a frame past the first touch was not refused (rc $rc_late)"; exit 1; }
[ "$rc_lift" = 1 ] && grep -q "its task has no container" "$work/lift_branch/label_report.md" \
  || { cat "$work/lift_branch.txt"; echo "a Lift branch was not refused (rc $rc_lift)"; exit 1; }
echo "label robosuite: ok"
