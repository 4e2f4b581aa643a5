#!/usr/bin/env bash
# Prints the path of a test Python (a virtual environment with the packages of a requirements file),
# creating it first when it is missing or was left half made:
#   python_env.sh            the third-party readers of tests/python/requirements.txt
#   python_env.sh robosuite  robosuite and its MuJoCo 3 (tests/python/robosuite_requirements.txt),
#                            which record the demonstrations `densereward label` is tested on
# Each lives in ~/.cache/densereward (under $XDG_CACHE_HOME when set), keyed on its requirements'
# content, so a second run, in any clone, reuses it; the first takes minutes (torch is large).
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:-}
requirements=tests/python/${kind:+${kind}_}requirements.txt
[ -f "$requirements" ] || { echo "python_env: no $requirements" >&2; exit 2; }
key=$(sha256sum "$requirements" | cut -c1-12)
cache=${XDG_CACHE_HOME:-$HOME/.cache}/densereward
prefix=venv${kind:+-$kind}
venv=$cache/$prefix-$key
if [ ! -f "$venv/.complete" ]; then
  echo "python_env: creating $venv from $requirements (minutes the first time)" >&2
  # Environments of earlier requirements of this kind go (each is GBs); venv-<key> and
  # venv-robosuite-<key> never match each other's pattern.
  if [ -z "$kind" ]; then rm -rf "$venv" "$cache"/venv-[0-9a-f][0-9a-f][0-9a-f][0-9a-f]*; else rm -rf "$venv" "$cache/$prefix"-*; fi
  mkdir -p "$cache"
  /usr/bin/python3 -m venv "$venv" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-input -r "$requirements" >&2
  touch "$venv/.complete"
fi
echo "$venv/bin/python"
