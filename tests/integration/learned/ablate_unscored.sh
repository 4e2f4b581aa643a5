#!/usr/bin/env bash
# `ablate` with an evaluation that scored no frame (a baseline scorer that fails on every frame):
# the table says n/a for it, and the run fails naming it, instead of printing MAE 0.000. And a test
# set made elsewhere (ablate.imported_tests: here a Bullet dataset generated beforehand) joins the
# cross-source table as its source.
# Usage: ablate_unscored.sh DENSEREWARD_BINARY FIXTURE_SCORER_DIR WORK_DIR
set -euo pipefail
cli=$1 scorers=$2 work=$3
configs=$(cd "$(dirname "$0")/../../../configs" && pwd)
rm -rf "$work" && mkdir -p "$work"
"$cli" generate "$configs/bullet.yaml" --episodes-per-mode 1 --seed 100002 --workers 2 --no-previews \
  --out "$work/imported" > "$work/imported.txt" 2>&1 || { cat "$work/imported.txt"; exit 1; }
cat > "$work/ablate.yaml" <<YAML
schema_version: 1
ablate:
  out: $work/out
  train_config: $configs/all_modes.yaml
  train_episodes_per_mode: 1
  seed: 1
  test_configs: [$configs/all_modes.yaml]
  test_episodes_per_mode: [1]
  imported_tests: [$work/imported]
  test_seed: 100001
  trainer_seeds: [0]
  history: [0]
  default_history: 0
  workers: 2
  camera: exterior
  baselines: [time_linear, failing]
trainer: { plugin: learned_trainer, epochs: 1, threads: 2, size: 32, epoch_samples: 64 }
YAML
set +e
"$cli" --plugin-path "$scorers" ablate "$work/ablate.yaml" > "$work/log.txt" 2>&1
rc=$?
set -e
[ "$rc" = 1 ] || { cat "$work/log.txt"; echo "ablate: expected exit 1, got $rc"; exit 1; }
grep -q "error: ablate: 2 evaluation(s) scored no frame (ablation.md gives n/a):" "$work/log.txt" \
  && grep -q "baseline on bullet: scorer 'failing' scored none of the" "$work/log.txt" \
  && grep -q "baseline on mujoco: scorer 'failing' scored none of the" "$work/log.txt" \
  || { cat "$work/log.txt"; echo "ablate did not name the evaluation that scored nothing"; exit 1; }
grep -q "| failing (no training) | n/a |" "$work/out/ablation.md" && grep -q "| failing | mujoco | n/a | n/a |.* 0.0% |" "$work/out/ablation.md" \
  || { cat "$work/out/ablation.md"; echo "no n/a row"; exit 1; }
grep -Eq "\| time_linear \(no training\) \| [0-9]" "$work/out/ablation.md" \
  || { cat "$work/out/ablation.md"; echo "time_linear not measured"; exit 1; }
grep -q "| mujoco (in-source) | bullet" "$work/out/ablation.md" \
  || { cat "$work/out/ablation.md"; echo "the imported test set is not a source of the cross-source table"; exit 1; }
echo "ablate with an unscored evaluation and an imported test set: ok"
