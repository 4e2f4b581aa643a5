"""The `densereward` command of a pip-installed package: the C++ program itself, not a re-implementation.

The launcher replaces its own process with the program (same arguments, same exit status, same
signals). It names its own interpreter in DENSEREWARD_PYTHON unless that is already set, so that
`densereward export lerobot` runs its exporter with this environment's pyarrow and PyAV
(pip install 'densereward[lerobot]') and needs no --python.
"""
import os
import sys

from . import _paths


def main():
    if not os.access(_paths.CLI, os.X_OK):
        sys.exit(f"densereward: the program {_paths.CLI} is missing from the installed package; reinstall it (pip install .)")
    os.environ.setdefault("DENSEREWARD_PYTHON", sys.executable)
    os.execv(_paths.CLI, ["densereward"] + sys.argv[1:])


if __name__ == "__main__":
    main()
