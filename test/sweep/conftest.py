"""Shared set-up of the sweep tests: one real embedded Dask cluster (2 worker processes) for
the whole session, started on first use."""

import pytest


@pytest.fixture(scope="session")
def client():
    from drill_sim_ros.sweep.execute import connect
    with connect(workers=2) as c:
        yield c
