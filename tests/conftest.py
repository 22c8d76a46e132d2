"""Test-wide set-up: no network. Every model must come from models/sdf/ (DRAKE_ALLOW_NETWORK=none)."""

import os

import pytest


def pytest_configure(config):
    os.environ["DRAKE_ALLOW_NETWORK"] = "none"
    os.environ.setdefault("MPLBACKEND", "Agg")
    cache = config.rootpath / ".pytest_cache" / "drake-offline"
    os.environ["GNOSYS_OFFLINE_CACHE"] = str(cache)
    from gnosys_drake.models import ensure_offline_parsing

    ensure_offline_parsing()


@pytest.fixture(scope="session")
def repo_root(pytestconfig):
    return pytestconfig.rootpath
