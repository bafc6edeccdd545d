"""The package imports where it is used (/usr/bin/python3 and Blender), explains a missing build, and
its re-exports and type stubs cover everything the extension exposes."""

import ast
import os
import re
import shutil
import subprocess
import sys

import pytest

import procedural_meshes
import shape_manifold
import shape_manifold._native as native
from repository_paths import PYTHON_PACKAGE_DIR, REPOSITORY

SYSTEM_PYTHON = "/usr/bin/python3"
BLENDER_SCRIPT = REPOSITORY / "tests" / "python" / "blender_smoke.py"


def public_names(namespace):
    return {name for name in dir(namespace) if not name.startswith("_")}


def run_python(code, package_parent, cwd):
    """Runs `code` in a fresh /usr/bin/python3 with only `package_parent` on PYTHONPATH."""
    environment = dict(os.environ, PYTHONPATH=str(package_parent))
    return subprocess.run([SYSTEM_PYTHON, "-c", code], cwd=cwd, env=environment, capture_output=True, text=True,
                          timeout=60)


def test_imports_in_system_python(tmp_path):
    result = run_python("import shape_manifold as sm; print(sm.__file__); "
                        "print(sm.MeshTopology.from_triangles(3, [[0, 1, 2]]).edge_count)", PYTHON_PACKAGE_DIR,
                        tmp_path)
    assert result.returncode == 0, result.stderr
    module_file, edge_count = result.stdout.split()
    assert module_file == str(PYTHON_PACKAGE_DIR / "shape_manifold" / "__init__.py")
    assert edge_count == "3"


@pytest.mark.skipif(shutil.which("blender") is None, reason="blender is not installed")
def test_imports_and_round_trips_in_blender():
    result = subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                             str(BLENDER_SCRIPT)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    marker = re.search(r"SHAPE_MANIFOLD_BLENDER_OK python=(\S+) edge_count=(\d+) round_trip_error=(\S+)",
                       result.stdout)
    assert marker, f"Blender printed no marker:\n{result.stdout}\n{result.stderr}"
    assert marker.group(1) == f"{sys.version_info.major}.{sys.version_info.minor}"
    assert int(marker.group(2)) == procedural_meshes.cube().topology().edge_count == 18
    assert float(marker.group(3)) < 1e-6  # float32 positions from Blender, unit cube


def copy_package_without_build(destination):
    """A copy of the pure-Python part of the package, as a fresh clone has it before building."""
    package = destination / "shape_manifold"
    package.mkdir()
    shutil.copy(PYTHON_PACKAGE_DIR / "shape_manifold" / "__init__.py", package)
    return package


def test_missing_build_says_how_to_build(tmp_path):
    copy_package_without_build(tmp_path)
    result = run_python("import shape_manifold", tmp_path, tmp_path)
    assert result.returncode != 0
    assert "ImportError" in result.stderr
    assert "scripts/build.sh" in result.stderr
    assert "/usr/bin/python3" in result.stderr


def test_build_for_another_python_names_the_python_it_was_built_for(tmp_path):
    package = copy_package_without_build(tmp_path)
    (package / "_native.cpython-312-x86_64-linux-gnu.so").write_bytes(b"")  # never loaded by 3.11
    result = run_python("import shape_manifold", tmp_path, tmp_path)
    assert result.returncode != 0
    assert "built for CPython 3.12" in result.stderr
    assert "scripts/build.sh" in result.stderr
    assert f"Python {sys.version_info.major}.{sys.version_info.minor}" in result.stderr


def test_package_reexports_the_whole_native_api_and_its_python_helpers():
    from shape_manifold import keyframe_names, mesh_files, quality
    python_names = {quality: {"reconstruction_mode"},
                    mesh_files: {"keyframe_files", "read_keyframes"},
                    keyframe_names: {"named_keyframes"}}
    assert public_names(native) == set(shape_manifold.__all__) - set().union(*python_names.values())
    for name in public_names(native):
        assert getattr(shape_manifold, name) is getattr(native, name)
    for module, names in python_names.items():
        for name in names:
            assert getattr(shape_manifold, name) is getattr(module, name)


def stub_definitions():
    """{name: set of member names} of the public classes and functions declared in _native.pyi; a class
    has the members of the stub's classes it derives from too (private helpers such as _Enum)."""
    tree = ast.parse((PYTHON_PACKAGE_DIR / "shape_manifold" / "_native.pyi").read_text())
    definitions = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            definitions[node.name] = set()
        elif isinstance(node, ast.ClassDef):
            members = {item.name for item in node.body if isinstance(item, ast.FunctionDef)}
            members |= {item.target.id for item in node.body if isinstance(item, ast.AnnAssign)}
            for base in node.bases:
                members |= definitions.get(getattr(base, "id", None), set())
            definitions[node.name] = members
    return {name: members for name, members in definitions.items() if not name.startswith("_")}


def test_stubs_declare_every_exposed_name_and_member():
    stubs = stub_definitions()
    assert set(stubs) == public_names(native)
    for name, members in stubs.items():
        exposed = getattr(native, name)
        if isinstance(exposed, type):
            exposed_members = public_names(exposed)
            if hasattr(exposed, "__members__"):  # a pybind11 enum: its values plus name and value
                exposed_members &= set(exposed.__members__) | {"name", "value"}
            if issubclass(exposed, BaseException):   # an exception: what it adds to Python's own
                exposed_members -= public_names(BaseException)
            assert exposed_members <= members, f"{name}: stub lacks {sorted(exposed_members - members)}"
            assert members - {"__init__", "__int__", "__index__", "__members__"} <= public_names(exposed), name


def test_every_exposed_function_and_class_is_documented():
    for name in public_names(native):
        assert (getattr(native, name).__doc__ or "").strip(), f"{name} has no docstring"
