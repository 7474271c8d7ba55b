"""The package installs with the C++ package (cmake --install) and imports from there."""

import os
import pathlib
import subprocess
import sys


def test_the_installed_package_imports_from_the_prefix(tmp_path):
    build, cmake = os.environ.get("WVS_BUILD_DIR"), os.environ.get("WVS_CMAKE", "cmake")
    assert build, "WVS_BUILD_DIR is not set: run the suite through ctest"
    subprocess.run([cmake, "--install", build, "--prefix", str(tmp_path)], check=True, capture_output=True)
    packages = list(tmp_path.glob("lib*/python3*/site-packages/wvs"))
    assert len(packages) == 1, f"no single wvs package under {tmp_path}: {packages}"
    assert list(packages[0].glob("_wvs*.so")), "the extension module is installed beside __init__.py"
    env = dict(os.environ, PYTHONPATH=str(packages[0].parent))
    script = "import wvs; print(wvs.__file__); print(wvs.exact_pair().n)"
    # cwd: `python -c` puts the working directory first on sys.path (ctest runs in build/python).
    out = subprocess.run([sys.executable, "-c", script], env=env, cwd=tmp_path, capture_output=True, text=True,
                         check=True)
    location, n = out.stdout.split()
    assert pathlib.Path(location).is_relative_to(tmp_path)
    assert abs(float(n) - 2.64604) < 1e-5  # README: the exact pair of the paper's case, 6 digits
