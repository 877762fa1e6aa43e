import os
import pathlib
import shutil
import subprocess

import pytest

# The repository root (python/tests/../..), for the tests that compare the
# installed package with the checkout (fixtures, examples).
ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def model():
    import softskin

    return softskin.Model.load("parallel-dragonskin10")


@pytest.fixture(autouse=True, scope="session")
def _headless():
    os.environ.setdefault("MPLBACKEND", "Agg")


def find_softskin_bin() -> str:
    """The `softskin` binary: $SOFTSKIN_BIN, else release/softskin in the
    cargo target directory ($CARGO_TARGET_DIR or target/), built if absent."""
    env = os.environ.get("SOFTSKIN_BIN")
    if env:
        return env
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    exe = target / "release" / "softskin"
    if not exe.exists():
        if shutil.which("cargo") is None:
            pytest.skip("no softskin binary and no cargo to build it")
        subprocess.run(
            ["cargo", "build", "-q", "--release", "-p", "softskin-cli"], cwd=ROOT, check=True
        )
    return str(exe)


@pytest.fixture(scope="session")
def softskin_exe() -> str:
    return find_softskin_bin()
