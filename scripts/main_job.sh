#!/usr/bin/env bash
# The main job on the embedded default config: installs what is needed, builds, then runs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
./build/bin/densereward plugins list
./build/bin/densereward config check configs/default.yaml
./build/bin/densereward generate configs/default.yaml --episodes 5 --out out/dataset --overwrite
./build/bin/densereward inspect out/dataset
./build/bin/densereward report out/dataset --out out/report  # open out/report/index.html in a browser
