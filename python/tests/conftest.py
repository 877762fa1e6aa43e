import os
import pathlib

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
