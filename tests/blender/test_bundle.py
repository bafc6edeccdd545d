"""The add-on zip carries every shared library its compiled module needs beyond the C and C++ runtime,
found through $ORIGIN, and asks the runtime for no newer symbol versions than SUPPORTED says: it loads on
a Linux system without the project's Debian packages (the README's platform table)."""

import pathlib
import re
import subprocess
import zipfile

import pytest

# What the zip may take from the system: glibc's and GCC's runtime libraries...
BASE_LIBRARIES = {"ld-linux-x86-64.so.2", "libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0", "librt.so.1",
                  "libstdc++.so.6", "libgcc_s.so.1"}
# ...up to these symbol versions (glibc 2.35 and GCC 11's libstdc++: Debian 12, Ubuntu 22.04, Fedora 35 and later).
SUPPORTED = {"GLIBC": (2, 35), "GLIBCXX": (3, 4, 29), "CXXABI": (1, 3, 13), "GCC": (7, 0, 0)}
NEEDS_FILE = re.compile(r"^\s*0x[0-9a-f]+: Version: \d+\s+File: (\S+)")
NEEDS_NAME = re.compile(r"^\s*0x[0-9a-f]+:\s+Name: ([A-Z]+)_([0-9.]+)")


@pytest.fixture(scope="module")
def bundle(addon_zip, tmp_path_factory):
    """The unzipped add-on's lib/shape_manifold folder."""
    folder = tmp_path_factory.mktemp("unzipped")
    with zipfile.ZipFile(addon_zip) as archive:
        archive.extractall(folder)
    return folder / "shape_manifold_addon" / "lib" / "shape_manifold"


def shared_objects(folder):
    return sorted(p for p in folder.iterdir() if p.name.endswith(".so") or ".so." in p.name)


def dynamic_section(binary):
    """(NEEDED sonames, RUNPATH entries) of an ELF file."""
    text = subprocess.run(["readelf", "-d", str(binary)], capture_output=True, text=True, check=True).stdout
    needed = re.findall(r"\(NEEDED\)\s+Shared library: \[(.+)\]", text)
    runpath = re.findall(r"\((?:RUNPATH|RPATH)\)\s+Library r(?:un)?path: \[(.+)\]", text)
    return needed, runpath


def version_needs(binary):
    """{file: [(prefix, version tuple)]} of the symbol versions an ELF file needs (readelf -V)."""
    text = subprocess.run(["readelf", "-V", "--wide", str(binary)], capture_output=True, text=True, check=True).stdout
    needs, current = {}, None
    for line in text.splitlines():
        if (match := NEEDS_FILE.match(line)):
            current = needs.setdefault(match.group(1), [])
        elif current is not None and (match := NEEDS_NAME.match(line)):
            current.append((match.group(1), tuple(int(part) for part in match.group(2).split("."))))
    return needs


def test_the_zip_ships_the_library_without_the_evidence_harness(addon_zip):
    names = zipfile.ZipFile(addon_zip).namelist()
    package = sorted(pathlib.PurePosixPath(n).name for n in names if "/lib/shape_manifold/" in n and n.endswith(".py"))
    assert package == ["__init__.py", "__main__.py", "cli.py", "domain_picture.py", "domain_scene.py",
                       "keyframe_names.py", "mesh_files.py", "quality.py", "sampling.py"]
    assert not [n for n in names if "evidence" in n or "measures" in n or "blender_baselines" in n]


def test_every_library_beyond_the_runtime_is_bundled_and_found_through_origin(bundle):
    binaries = shared_objects(bundle)
    bundled = {binary.name for binary in binaries}
    assert any(name.startswith("_native") for name in bundled), bundled
    for binary in binaries:
        needed, runpath = dynamic_section(binary)
        outside = set(needed) - BASE_LIBRARIES - bundled
        assert not outside, f"{binary.name} needs {sorted(outside)}, neither bundled nor part of the runtime"
        assert runpath == ["$ORIGIN"], f"{binary.name}: run path {runpath}"


def test_no_symbol_version_newer_than_the_supported_runtime(bundle):
    for binary in shared_objects(bundle):
        for library, versions in version_needs(binary).items():
            if library not in BASE_LIBRARIES:
                continue
            for prefix, version in versions:
                assert prefix in SUPPORTED and version <= SUPPORTED[prefix], \
                    f"{binary.name} needs {prefix}_{'.'.join(map(str, version))} from {library}"


def test_the_module_loads_with_the_systems_copies_hidden(bundle):
    """In a private mount namespace /dev/null covers every system copy of a bundled library; the module
    still imports, from the bundle."""
    bundled = {p.name for p in shared_objects(bundle)}
    cache = subprocess.run(["ldconfig", "-p"], capture_output=True, text=True, check=True).stdout
    system = re.findall(r"^\s*(\S+) \(libc6,x86-64[^)]*\) => (\S+)$", cache, re.MULTILINE)
    hidden = sorted({str(pathlib.Path(path).resolve()) for soname, path in system if soname in bundled})
    assert hidden, "no system copy of a bundled library to hide: the test would prove nothing"
    hide = "".join(f"mount --bind /dev/null '{path}' && " for path in hidden)
    load = (f"/usr/bin/python3 -c \"import sys; sys.path.insert(0, '{bundle.parent}'); import shape_manifold as sm; "
            f"print(sm._native.__file__, sm.KeyframeSequence(3, [0, 1, 2]).weights_at(0.5).sum())\"")
    probe = subprocess.run(["unshare", "--mount", "true"], capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip(f"no private mount namespace here ({probe.stderr.strip()})")
    result = subprocess.run(["unshare", "--mount", "sh", "-c", hide + load], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert str(bundle) in result.stdout and result.stdout.split()[-1] == "1.0", result.stdout
