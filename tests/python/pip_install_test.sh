#!/usr/bin/env bash
# `pip install .` as a Python user does it: a fresh virtual environment of Debian's Python, the package
# built by pyproject.toml (scikit-build-core driving the project's CMake build, served by the ccache
# scripts/build.sh filled), then everything used from outside the source tree:
#   - the Debian-packages check names scripts/install_deps.sh (CMake told yaml-cpp is missing);
#   - without the extras: import, Config, Scorer, Dataset of a 2-episode dataset that the venv's own
#     `densereward` generated with the packaged config and plugins; Env refused naming [gym];
#     `export lerobot` refused naming [lerobot], without a traceback;
#   - the versions agree: `densereward --version`, the wheel's metadata, densereward.__version__, the
#     SDK's CMake package inside the package;
#   - with the extras' requirements (read from the installed metadata): gymnasium.make of the
#     registered id and 10 steps; `export lerobot` with no --python, read back with pyarrow.
# Usage: tests/python/pip_install_test.sh [WORK_DIR]   (a temporary folder by default)
set -euo pipefail
cd "$(dirname "$0")/../.."
src=$PWD
work=${1:-$(mktemp -d)}
rm -rf "$work" && mkdir -p "$work"
venv=$work/venv
py=$venv/bin/python
fail() { echo "pip_install_test: $*" >&2; exit 1; }

# scripts/build.sh's compiler and cache settings, so the wheel's compiles are ccache hits.
export CCACHE_BASEDIR=$src CCACHE_NOHASHDIR=1 CMAKE_BUILD_PARALLEL_LEVEL=$(nproc) CC=cc CXX=c++
unset PYTHONPATH DENSEREWARD_PYTHON DENSEREWARD_PLUGIN_PATH
pip_quiet=(--disable-pip-version-check --no-input --quiet)

/usr/bin/python3 -m venv "$venv"

echo "-- a build without a Debian package names the install script"
set +e
"$venv/bin/pip" install "${pip_quiet[@]}" "$src" --config-settings=build-dir="$work/bad-build" \
  --config-settings=cmake.define.CMAKE_DISABLE_FIND_PACKAGE_yaml-cpp=TRUE > "$work/bad.txt" 2>&1
rc=$?
set -e
[ "$rc" != 0 ] || fail "the build without yaml-cpp succeeded"
grep -q "yaml-cpp (Debian: libyaml-cpp-dev)" "$work/bad.txt" && grep -q "scripts/install_deps.sh" "$work/bad.txt" \
  || { cat "$work/bad.txt"; fail "the missing package and scripts/install_deps.sh are not named"; }
"$py" -c "import densereward" 2> /dev/null && fail "a failed build left a package installed"

echo "-- pip install ."
start=$(date +%s)
"$venv/bin/pip" install "${pip_quiet[@]}" "$src" > "$work/install.txt" 2>&1 || { cat "$work/install.txt"; fail "pip install . failed"; }
echo "   built and installed in $(( $(date +%s) - start )) s"

cd "$work"  # from here on nothing of the source tree is on any path
"$venv/bin/densereward" --version > version.txt
cli_version=$(sed -n 's/^densereward \([0-9.]*\) .*/\1/p' version.txt)
[ -n "$cli_version" ] || { cat version.txt; fail "densereward --version printed no version"; }
cfg_dir=$("$py" -c "import densereward, os; print(os.path.dirname(densereward.default_config()))")
case "$cfg_dir" in "$venv"/*) ;; *) fail "the packaged configs are not the installed package's: $cfg_dir" ;; esac
"$venv/bin/densereward" plugins describe mujoco | grep -q "file: $venv/.*/densereward/lib/densereward/plugins/densereward_mujoco.so" \
  || fail "the mujoco plugin is not the installed package's"
"$venv/bin/densereward" generate "$cfg_dir/default.yaml" --episodes 2 --out ds --seed 1 > generate.txt 2>&1 \
  || { cat generate.txt; fail "the venv's densereward generate failed"; }

"$py" - "$cli_version" <<'EOF'
import glob, importlib.metadata, os, re, sys
import densereward
import numpy as np

cli_version = sys.argv[1]
wheel_version = importlib.metadata.version("densereward")
package = os.path.dirname(densereward.__file__)
(sdk,) = glob.glob(os.path.join(package, "lib", "cmake", "DenseReward", "DenseRewardConfigVersion.cmake"))
sdk_version = re.search(r'set\(PACKAGE_VERSION "([0-9.]+)"\)', open(sdk).read()).group(1)
versions = {"cli": cli_version, "wheel": wheel_version, "module": densereward.__version__, "sdk": sdk_version}
assert len(set(versions.values())) == 1, f"versions disagree: {versions}"

try:
    import gymnasium  # noqa: F401
    sys.exit("gymnasium is installed without the [gym] extra")
except ImportError:
    pass
cfg = densereward.Config(densereward.default_config())
assert cfg.source == densereward.default_config(), cfg.source
data = densereward.Dataset("ds")
assert len(data) == 2, len(data)
oracle = densereward.Scorer("oracle")
try:
    densereward.Env
    sys.exit("densereward.Env was given without gymnasium")
except ImportError as e:
    assert "densereward[gym]" in str(e), str(e)
print(f"   versions agree ({cli_version}); Config, Dataset ({len(data)} episodes), Scorer work without gymnasium")
EOF

echo "-- export lerobot without the [lerobot] extra"
set +e
"$venv/bin/densereward" export lerobot ds --out lerobot > export_bad.txt 2>&1
rc=$?
set -e
[ "$rc" != 0 ] && grep -q "densereward\[lerobot\]" export_bad.txt && ! grep -q "Traceback" export_bad.txt \
  || { cat export_bad.txt; fail "export lerobot without pyarrow/PyAV: expected a refusal naming the extra, no traceback (rc $rc)"; }

echo "-- the extras' requirements, as the installed metadata declares them"
mapfile -t extras < <("$py" - <<'EOF'
import importlib.metadata, re
for r in importlib.metadata.requires("densereward"):
    if re.search(r'extra == "(gym|lerobot)"', r):
        print(r.split(";")[0].strip())
EOF
)
[ "${#extras[@]}" -ge 4 ] || fail "the extras declare too little: ${extras[*]}"
"$venv/bin/pip" install "${pip_quiet[@]}" "${extras[@]}" > extras.txt 2>&1 || { cat extras.txt; fail "installing ${extras[*]} failed"; }

"$py" - <<'EOF'
import gymnasium
import densereward  # registers the ids

env = gymnasium.make("densereward/PickLift-v0")
obs, info = env.reset(seed=3)
for _ in range(10):
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert not truncated or "physics_fault" in info
assert info["step"] == 10, info["step"]
env.close()
print("   gymnasium.make('densereward/PickLift-v0'): 10 steps")
EOF

"$venv/bin/densereward" export lerobot ds --out lerobot > export.txt 2>&1 || { cat export.txt; fail "export lerobot with the extra failed"; }
grep -q "wrote 2 episodes" export.txt || { cat export.txt; fail "export lerobot wrote something else"; }
"$py" - <<'EOF'
import glob, json
import pyarrow.parquet as pq

info = json.load(open("lerobot/meta/info.json"))
assert info["total_episodes"] == 2, info["total_episodes"]
rows = sum(pq.read_table(f).num_rows for f in glob.glob("lerobot/data/chunk-*/file-*.parquet"))
assert rows == info["total_frames"] > 0, (rows, info["total_frames"])
print(f"   export lerobot with the venv's own Python: 2 episodes, {rows} frames")
EOF
echo "pip_install_test: passed"
