import importlib.util
import os

import pytest

os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")


@pytest.fixture
def tmp_h5(tmp_path):
    return str(tmp_path / "run.h5")


@pytest.fixture(scope="module")
def script(request):
    """The benchmark script named by the test module's ``SCRIPT`` (benchmarks/NAME.py,
    not a package) loaded as the module NAME."""
    path = request.module.SCRIPT
    name = os.path.splitext(os.path.basename(path))[0]
    spec = importlib.util.spec_from_file_location(name, path)
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m
