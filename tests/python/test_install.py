"""cmake --install puts the module into the prefix's Python package path
(apps/python/CMakeLists.txt), where a plain `import gsashape` finds it."""
import glob
import os
import shutil
import subprocess
import sys

import pytest


def test_install_puts_an_importable_module_under_the_prefix(tmp_path):
    build = os.environ.get("GSASHAPE_BUILD_DIR")
    cmake = shutil.which("cmake")
    if not build or not cmake:
        pytest.fail("needs GSASHAPE_BUILD_DIR (set by CTest) and cmake on PATH")
    prefix = tmp_path / "prefix"
    subprocess.run([cmake, "--install", build, "--prefix", str(prefix), "--component", "python"],
                   check=True, capture_output=True)
    found = glob.glob(str(prefix / "lib" / "**" / "gsashape*.so"), recursive=True)
    assert len(found) == 1, found
    site = os.path.dirname(found[0])
    assert site.endswith(os.path.join("python3", "dist-packages")) or "site-packages" in site
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = site
    r = subprocess.run([sys.executable, "-c", "import gsashape; print(gsashape.__file__); "
                        "print(gsashape.Uniform(0, 1))"], env=env, capture_output=True,
                       text=True, check=True)
    assert r.stdout.splitlines() == [found[0], "uniform:0:1"]
