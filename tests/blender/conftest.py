"""Fixtures of the add-on tests: the add-on zip built once per session (scripts/build_addon.sh) and
installed as a user installs it into a private BLENDER_USER_SCRIPTS folder, and a runner of Blender.

    /usr/bin/python3 -m pytest -q tests/blender

Environment:
  SHAPE_MANIFOLD_ADDON_ZIP=path   use this zip instead of building one
  SHAPE_MANIFOLD_ADDON_BUILD=0    bundle the compiled module already in python/shape_manifold/ (no CMake)
  BLENDER=path                    the Blender to run (default: blender on PATH)
"""

import os
import pathlib
import shutil
import subprocess

import pytest

REPOSITORY = pathlib.Path(__file__).resolve().parents[2]
SCRIPTS = pathlib.Path(__file__).resolve().parent / "scripts"
BLENDER = os.environ.get("BLENDER") or shutil.which("blender")
# The scripts run inside Blender (ui_test.py among them), never under pytest.
collect_ignore = ["scripts"]


def pytest_configure(config):
    config.addinivalue_line("markers", "ui: needs Xvfb and a real Blender window")


class BlenderRun:
    """Runs Blender with a script and returns the completed process; fails the test on a non-zero exit."""

    def __init__(self, user_scripts):
        self.user_scripts = user_scripts

    def __call__(self, script, *arguments, blend=None, factory=True, background=True, timeout=180,
                 user_scripts="default", prefix=(), extra_args=(), check=True):
        command = list(prefix) + [BLENDER]
        if background:
            command.append("-b")
        if factory:
            command.append("--factory-startup")
        if blend is not None:
            command.append(str(blend))
        command += list(extra_args) + ["--python-exit-code", "1", "--python", str(SCRIPTS / script), "--",
                                       *map(str, arguments)]
        environment = dict(os.environ)
        scripts_dir = self.user_scripts if user_scripts == "default" else user_scripts
        if scripts_dir is None:
            environment.pop("BLENDER_USER_SCRIPTS", None)
        else:
            environment["BLENDER_USER_SCRIPTS"] = str(scripts_dir)
        process = subprocess.run(command, capture_output=True, text=True, timeout=timeout, env=environment)
        if check and process.returncode != 0:
            pytest.fail(f"{' '.join(command)} exited with {process.returncode}\n--- stdout\n"
                        f"{process.stdout[-6000:]}\n--- stderr\n{process.stderr[-4000:]}")
        return process


@pytest.fixture(scope="session")
def addon_zip():
    if BLENDER is None:
        pytest.skip("blender is not installed")
    given = os.environ.get("SHAPE_MANIFOLD_ADDON_ZIP")
    if given:
        return pathlib.Path(given)
    command = ["bash", str(REPOSITORY / "scripts" / "build_addon.sh")]
    if os.environ.get("SHAPE_MANIFOLD_ADDON_BUILD", "1") == "0":
        command.append("--no-build")
    process = subprocess.run(command, capture_output=True, text=True, timeout=1800)
    if process.returncode != 0:
        pytest.fail(f"scripts/build_addon.sh failed:\n{process.stdout[-4000:]}\n{process.stderr[-4000:]}")
    return REPOSITORY / "dist" / "shape_manifold_addon.zip"


@pytest.fixture(scope="session")
def user_scripts(addon_zip, tmp_path_factory):
    """A BLENDER_USER_SCRIPTS folder with the add-on installed from the zip (Preferences > Install)."""
    folder = tmp_path_factory.mktemp("blender_user") / "scripts"
    folder.mkdir()
    process = BlenderRun(folder)(REPOSITORY / "scripts" / "blender_install_addon.py", addon_zip)
    assert "SHAPE_MANIFOLD_NATIVE ok=True" in process.stdout, process.stdout[-3000:]
    return folder


@pytest.fixture(scope="session")
def blender(user_scripts):
    return BlenderRun(user_scripts)


@pytest.fixture(scope="session")
def results_dir():
    """Where tests leave files worth looking at (screenshots): results/blender_tests/."""
    folder = REPOSITORY / "results" / "blender_tests"
    folder.mkdir(parents=True, exist_ok=True)
    return folder
