"""Peer packages for the tests: locally a missing one skips its tests with a message; with
CI=true a missing peer is a failure (scripts/test installs them all)."""

import importlib
import os

import pytest


def peer(name: str):
    """Imports the peer package ``name`` or skips (fails under CI=true); callable in a test or
    at a module's top level (then the whole module skips, or fails in CI)."""
    try:
        return importlib.import_module(name)
    except ImportError as e:
        if os.environ.get("CI") == "true":
            pytest.fail(f"peer package {name} is missing in CI: {e}")
        pytest.skip(f"{name} is not installed ({e}); scripts/test installs it", allow_module_level=True)
