#!/usr/bin/env bash
# The datasets a refactoring must not change: fixed configs and seeds on every engine, all six
# modes (three on Simbody, below), one and two workers, a run killed and resumed, a sharded run
# merged. Each dataset's digest (dataset_digest.py: seeds, modes, instructions, events, SHA-256 of
# every array) must equal the one recorded in tests/fixtures/digests/ when the datasets were last
# meant to change.
#
# Usage: behaviour_digests.sh DENSEREWARD_BINARY WORK_DIR [PART] [--record]
#   PART      mujoco (one and two workers, threads and processes, sharded, killed and resumed),
#             bullet, simbody, or all (the default); ctest runs the parts as tests of their own.
#   --record  write the digests instead of comparing (after a change that is meant to change the
#             data, e.g. of seeds or labels; say so in the commit).
# The camera frames come from Mesa's llvmpipe: a machine with another Mesa may draw other pixels.
set -euo pipefail
cli=$1 work=$2 part=all mode=compare
for a in "${@:3}"; do
  case $a in
    --record) mode=--record ;;
    mujoco | bullet | simbody | all) part=$a ;;
    *) echo "behaviour_digests.sh: unknown argument '$a' (PART is mujoco, bullet, simbody or all)" >&2; exit 2 ;;
  esac
done
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
recorded="$root/tests/fixtures/digests"
# Simbody calls LAPACK, and OpenBLAS (which takes the libblas.so.3 and liblapack.so.3 alternatives
# over when installed) rounds otherwise than the reference BLAS, with kernels that differ by CPU: the
# same seed gives other Simbody episodes. The digests are of the reference libraries (Debian's
# libblas3 and liblapack3), so the runs load those whichever the alternatives name.
triplet=$(gcc -dumpmachine 2>/dev/null || echo x86_64-linux-gnu)
reference_blas="/usr/lib/$triplet/blas:/usr/lib/$triplet/lapack"
for lib in "/usr/lib/$triplet/blas/libblas.so.3" "/usr/lib/$triplet/lapack/liblapack.so.3"; do
  [ -e "$lib" ] || { echo "behaviour_digests.sh: $lib is missing; the digests are of the reference BLAS and LAPACK (apt-get install libblas3 liblapack3)" >&2; exit 2; }
done
export LD_LIBRARY_PATH="$reference_blas${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
rm -rf "$work" && mkdir -p "$work"
small=(--no-previews --seed 7 --episodes-per-mode 1 --set cameras.0.width=32 --set cameras.0.height=32
       --set cameras.1.width=32 --set cameras.1.height=32)
failed=0

check() {  # NAME DIR: compare (or record) the digest of a finished run
  local name=$1 dir=$2
  /usr/bin/python3 "$here/dataset_digest.py" "$dir" > "$work/$name.digest"
  if [ "$mode" = "--record" ]; then
    mkdir -p "$recorded" && cp "$work/$name.digest" "$recorded/$name.txt"
    echo "recorded $name: $(wc -l < "$work/$name.digest") episodes"
  elif diff -u "$recorded/$name.txt" "$work/$name.digest" > "$work/$name.diff"; then
    echo "same as recorded: $name ($(wc -l < "$work/$name.digest") episodes)"
  else
    echo "DIFFERENT from tests/fixtures/digests/$name.txt:"; cat "$work/$name.diff"; failed=1
  fi
}
run() {  # NAME CONFIG ARGS...: generate, then check
  local name=$1 config=$2; shift 2
  "$cli" generate "$root/configs/$config" "${small[@]}" "$@" --out "$work/$name" > "$work/$name.log" 2>&1 ||
    { tail -20 "$work/$name.log"; echo "FAIL: $name did not generate"; exit 1; }
  check "$name" "$work/$name"
}

finish() {
  if [ "$failed" != 0 ]; then
    echo "FAIL: datasets differ from the recorded digests (a change meant to alter them records anew with --record)"
    exit 1
  fi
  echo "behaviour digests ($part): every dataset as recorded"
  exit 0
}

case $part in bullet | all) run bullet bullet.yaml ;; esac
# Simbody with three modes: grasp, hold, release and a drop. Its collision mode integrates at 1e-6 s
# steps in the second it holds after the strike (this seed's episode takes over half an hour), and
# its smooth and recover episodes take minutes each; failure_modes_test runs those three modes on
# Simbody with seeds of its own.
case $part in simbody | all) run simbody simbody.yaml --modes success,miss,fall ;; esac
case $part in bullet | simbody) finish ;; esac

run mujoco all_modes.yaml
run mujoco_2_workers all_modes.yaml --workers 2 --isolation thread
run mujoco_2_processes all_modes.yaml --workers 2 --isolation process

# Sharded by hand and merged.
for k in 0 1; do
  "$cli" generate "$root/configs/all_modes.yaml" "${small[@]}" --shard "$k/2" --out "$work/sharded" > "$work/shard$k.log" 2>&1 ||
    { tail -20 "$work/shard$k.log"; exit 1; }
done
"$cli" merge "$work/sharded" --out "$work/merged" > "$work/merge.log" 2>&1 || { cat "$work/merge.log"; exit 1; }
check mujoco_sharded_merged "$work/merged"

# Killed once two slots are committed, then resumed.
"$cli" generate "$root/configs/all_modes.yaml" "${small[@]}" --episodes-per-shard 2 --out "$work/resumed" \
  > "$work/killed.log" 2>&1 &
pid=$!
for _ in $(seq 1200); do
  [ -f "$work/resumed/journal.jsonl" ] && [ "$(wc -l < "$work/resumed/journal.jsonl")" -ge 2 ] && break
  sleep 0.1
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
"$cli" generate "$root/configs/all_modes.yaml" "${small[@]}" --episodes-per-shard 2 --resume "$work/resumed" \
  > "$work/resumed.log" 2>&1 || { tail -20 "$work/resumed.log"; exit 1; }
check mujoco_killed_resumed "$work/resumed"
finish
