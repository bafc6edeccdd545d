"""Makes compiled Python modules self-contained: copies every shared library they need, directly or
through another library, beside them, except the C and C++ runtime every Linux has (BASE_LIBRARIES), and
points their run path at their own folder ($ORIGIN), so that the loader finds the copies first.

    python3 scripts/bundle_libraries.py FOLDER     (the folder holding _native*.so)

Uses ldd (to resolve what the system would load) and patchelf (Debian's patchelf package).
"""

import pathlib
import re
import shutil
import subprocess
import sys

# Libraries of glibc and of GCC's C++ runtime: present on every Linux system Blender runs on.
BASE_LIBRARIES = {"linux-vdso.so.1", "ld-linux-x86-64.so.2", "libc.so.6", "libm.so.6", "libdl.so.2",
                  "libpthread.so.0", "librt.so.1", "libstdc++.so.6", "libgcc_s.so.1"}
LDD_LINE = re.compile(r"^\s*(\S+)\s+=>\s+(\S+)\s+\(0x[0-9a-f]+\)$")


def resolved_libraries(binary):
    """{soname: path} of every library the loader would load for `binary` (ldd), outside BASE_LIBRARIES."""
    output = subprocess.run(["ldd", str(binary)], capture_output=True, text=True, check=True).stdout
    found = {}
    for line in output.splitlines():
        match = LDD_LINE.match(line)
        if match and match.group(1) not in BASE_LIBRARIES:
            found[match.group(1)] = pathlib.Path(match.group(2))
    return found


def bundle(folder):
    """Copies the libraries the modules in `folder` need into it and sets every run path to $ORIGIN;
    returns the sonames copied."""
    folder = pathlib.Path(folder)
    modules = sorted(folder.glob("_native*.so"))
    if not modules:
        raise SystemExit(f"bundle_libraries.py: no _native*.so in {folder}")
    needed = {}
    for module in modules:
        needed.update(resolved_libraries(module))
    for soname, path in sorted(needed.items()):
        if path.parent.resolve() != folder.resolve():
            shutil.copy2(path.resolve(), folder / soname)
    for binary in modules + [folder / soname for soname in needed]:
        subprocess.run(["patchelf", "--set-rpath", "$ORIGIN", str(binary)], check=True)
    return sorted(needed)


if __name__ == "__main__":
    copied = bundle(sys.argv[1])
    print(f"bundled beside the module: {', '.join(copied) or 'nothing'}")
