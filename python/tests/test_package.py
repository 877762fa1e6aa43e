"""The wheel: one abi3 extension, stubs and py.typed shipped, stubtest clean."""
import importlib.util
import pathlib
import shutil
import subprocess
import sys

import pytest

import softskin
from softskin import _softskin


def test_version_and_names():
    assert softskin.__version__ == _softskin.__version__
    for name in softskin.__all__:
        assert hasattr(softskin, name), name
    assert set(softskin.presets()) == {
        "parallel-ecoflex0050",
        "parallel-dragonskin10",
        "parallel-smoothsil936",
        "twisting-ecoflex0050",
        "twisting-dragonskin10",
        # their calibrated twins (issue 17, docs/calibration.md)
        "parallel-ecoflex0050-calibrated",
        "parallel-dragonskin10-calibrated",
        "parallel-smoothsil936-calibrated",
        "twisting-ecoflex0050-calibrated",
        "twisting-dragonskin10-calibrated",
    }
    assert "[body]" in softskin.preset_source("twisting-dragonskin10")


def test_extension_is_abi3():
    path = pathlib.Path(_softskin.__file__)
    assert ".abi3." in path.name, path.name


def test_stubs_and_marker_ship_in_the_package():
    pkg = pathlib.Path(softskin.__file__).parent
    assert (pkg / "py.typed").is_file()
    assert (pkg / "_softskin.pyi").is_file()


def test_plot_is_lazy_and_optional():
    # importing softskin does not import matplotlib
    code = "import sys, softskin; assert 'matplotlib' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy not installed")
def test_stubtest(tmp_path):
    # mypy's stubtest: the stubs (and the package's annotations) against the runtime module
    r = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "softskin"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy not installed")
def test_examples_type_check(root, tmp_path):
    # the public API as the stubs describe it is usable by a type checker
    r = subprocess.run(
        [sys.executable, "-m", "mypy", "--no-incremental", "--ignore-missing-imports", "--cache-dir", str(tmp_path),
         str(root / "python" / "examples")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr
