#!/usr/bin/env bash
# Prints the path of the test suite's Python (a virtual environment with the third-party readers of
# tests/python/requirements.txt), creating it first when it is missing or was left half made.
# It lives in ~/.cache/densereward (under $XDG_CACHE_HOME when set), keyed on the requirements' content,
# so a second run, in any clone, reuses it; the first takes minutes (torch is large).
set -euo pipefail
cd "$(dirname "$0")/.."
requirements=tests/python/requirements.txt
key=$(sha256sum "$requirements" | cut -c1-12)
cache=${XDG_CACHE_HOME:-$HOME/.cache}/densereward
venv=$cache/venv-$key
if [ ! -f "$venv/.complete" ]; then
  echo "python_env: creating $venv from $requirements (minutes the first time)" >&2
  # Environments of earlier requirements go (each is several GB).
  rm -rf "$venv" "$cache"/venv-*
  mkdir -p "$cache"
  /usr/bin/python3 -m venv "$venv" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-input -r "$requirements" >&2
  touch "$venv/.complete"
fi
echo "$venv/bin/python"
