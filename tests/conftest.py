import os

import pytest

os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")


@pytest.fixture
def tmp_h5(tmp_path):
    return str(tmp_path / "run.h5")
