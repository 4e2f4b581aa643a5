#!/usr/bin/env bash
# The main job on the embedded default (MuJoCo): installs what is needed, builds, then makes a small
# dataset of all six modes (success and the five failures: collision, miss, fall, smooth, recover;
# configs/all_modes.yaml, three episodes of each), scores it with the oracle and a baseline, and
# writes its report: open out/report/index.html in a browser.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
cli=./build/bin/densereward
$cli plugins list
$cli config check configs/all_modes.yaml
$cli generate configs/all_modes.yaml --episodes-per-mode 3 --workers "$(nproc)" --out out/dataset --overwrite
$cli inspect out/dataset
$cli eval out/dataset --scorer oracle --scorer time_linear --out out/eval
$cli report out/dataset --eval out/eval/oracle --eval out/eval/time_linear --out out/report
echo "main job: 18 labelled episodes of six modes in out/dataset; open out/report/index.html in a browser"
