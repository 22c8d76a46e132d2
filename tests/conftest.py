"""Test-wide set-up: no network. Every model must come from models/sdf/.

``DRAKE_ALLOW_NETWORK=meshcat`` forbids Drake every download and allows only Meshcat's own
server on localhost, which the HTML recordings need.
"""

import os

import pytest


def pytest_configure(config):
    os.environ["DRAKE_ALLOW_NETWORK"] = "meshcat"
    os.environ.setdefault("MPLBACKEND", "Agg")
    cache = config.rootpath / ".pytest_cache" / "drake-offline"
    os.environ["GNOSYS_OFFLINE_CACHE"] = str(cache)
    from gnosys_drake.models import ensure_offline_parsing

    ensure_offline_parsing()


@pytest.fixture(scope="session")
def repo_root(pytestconfig):
    return pytestconfig.rootpath
