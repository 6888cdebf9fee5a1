"""Fixtures of the add-on tests; the helpers (and the `whitted` package path) are in
blender_helpers.py, so that this file and tests/core's conftest never shadow each other."""
import os
import sys

import pytest

from blender_helpers import bpy

_EXIT = {"status": 0}


def pytest_sessionfinish(session, exitstatus):
    _EXIT["status"] = int(exitstatus)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    """Leave without C exit handlers once the results are printed: bpy 4.5 can hang for
    good in its GlobalState destructor at exit (gdb: pthread_cond_destroy on a condition
    variable its delayed-close thread still waits on), which held a CI run until its
    timeout after every test had finished."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(_EXIT["status"])


@pytest.fixture(scope="session")
def whitted():
    import whitted as package
    package.register()
    yield package
    package.unregister()


@pytest.fixture
def scene(whitted):
    """An empty scene (no world: black), WHITTED selected, a small square output."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = "WHITTED"
    sc.render.resolution_x = sc.render.resolution_y = 48
    sc.render.resolution_percentage = 100
    sc.render.image_settings.file_format = "OPEN_EXR"
    sc.render.image_settings.color_depth = "32"
    return sc


