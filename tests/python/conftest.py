"""Shared fixtures of the Python module's tests: the module itself (from
build/python, PYTHONPATH set by CTest) and the program it must agree with
(build/bin/gsashape, path in $GSASHAPE_BIN)."""
import json
import os
import subprocess

import pytest


def gsashape_bin():
    path = os.environ.get("GSASHAPE_BIN")
    if not path:
        here = os.path.dirname(os.path.abspath(__file__))
        path = os.path.join(here, "..", "..", "build", "bin", "gsashape")
    return path


@pytest.fixture(scope="session")
def cli():
    """Runs the program and returns its parsed --json output (exit code 0 required)."""
    path = gsashape_bin()
    if not os.path.exists(path):
        pytest.fail(f"{path}: the gsashape program is not built (GSASHAPE_BIN)")

    def run(*args, expect=0):
        r = subprocess.run([path, *args, "--json"], capture_output=True, text=True, check=False)
        assert r.returncode == expect, r.stderr
        return json.loads(r.stdout)

    return run


@pytest.fixture(scope="session")
def cli_path():
    return gsashape_bin()


def write_csv(path, header, rows):
    """A CSV with every number at 17 significant digits, so the program and
    NumPy parse the same doubles."""
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(repr(float(v)) for v in r) + "\n")
