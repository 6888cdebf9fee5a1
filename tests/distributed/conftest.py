"""One 2-worker LocalCluster on 127.0.0.1 for the directory, stopped at the end."""
import pytest

from core.distributed.jobs import dask_runner


@pytest.fixture(scope="session")
def cluster():
    with dask_runner(local_workers=2, timeout=60) as runner:
        yield runner
