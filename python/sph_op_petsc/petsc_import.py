"""Importing petsc4py built with the index width of an export.

PETSc reads the header of a binary file as ``PetscInt``, so a file written with
``--petsc-index 64`` loads only in a PETSc configured ``--with-64-bit-indices`` and a
32-bit file only in a default build. ``PETSC_DIR``, when set, selects the build (the
standard petsc4py mechanism). Without it, Debian's side-by-side builds are tried
first (``python3-petsc4py-real`` under ``/usr/lib/petscdir/petsc3.*``,
``python3-petsc4py-64-real`` under ``/usr/lib/petscdir/petsc64-*``, as Debian's README
of python3-petsc4py describes), then the default import.
"""
import glob
import importlib
import os
import sys


class PetscUnavailable(Exception):
    """petsc4py with the wanted index width cannot be imported."""


def _try(petsc_dir):
    """Imports petsc4py (with PETSC_DIR = petsc_dir if given); returns PETSc or None."""
    if petsc_dir is not None:
        os.environ["PETSC_DIR"] = petsc_dir
        path = os.path.join(petsc_dir, "lib/python3/dist-packages")
        if path not in sys.path:
            sys.path.insert(0, path)
    for name in list(sys.modules):
        if name == "petsc4py" or name.startswith("petsc4py."):
            del sys.modules[name]
    try:
        petsc4py = importlib.import_module("petsc4py")
        petsc4py.init([sys.argv[0]])
        return importlib.import_module("petsc4py.PETSc")
    except ImportError:
        return None


def _bits(PETSc):
    import numpy as np

    return np.dtype(PETSc.IntType).itemsize * 8


def import_petsc(index_bits):
    """petsc4py's PETSc module with ``index_bits``-bit PetscInt and real double scalars."""
    given = os.environ.get("PETSC_DIR")
    if given:
        candidates = [given]
    else:
        # Debian's builds first, so that one process never loads two PETSc libraries.
        pattern = "petsc64-*" if index_bits == 64 else "petsc3.*"
        candidates = sorted(glob.glob(f"/usr/lib/petscdir/{pattern}/*-real"))[-1:] + [None]
    seen = []
    for c in candidates:
        PETSc = _try(c)
        if PETSc is None:
            seen.append(f"{c or 'default'}: no petsc4py")
            continue
        bits = _bits(PETSc)
        scalar = str(PETSc.ScalarType)
        if bits == index_bits and "float64" in scalar:
            return PETSc
        seen.append(f"{c or 'default'}: {bits}-bit indices, {scalar}")
        if given:
            break
    raise PetscUnavailable(
        f"petsc4py with {index_bits}-bit indices and real double scalars is not importable by "
        f"{sys.executable} ({'; '.join(seen)}); install python3-petsc4py"
        f"{'-64-real' if index_bits == 64 else ''} or set PETSC_DIR"
    )


if __name__ == "__main__":
    # `petsc_import.py 32 64`: exit 0 when every listed width imports (each in its own
    # process, as one process loads one PETSc).
    import subprocess

    for bits in sys.argv[1:] or ["32"]:
        code = f"import sys; sys.path.insert(0, {os.path.dirname(os.path.abspath(__file__))!r}); " \
            f"from petsc_import import import_petsc; import_petsc({int(bits)})"
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        if r.returncode != 0:
            print(r.stderr.strip().splitlines()[-1] if r.stderr.strip() else f"{bits}: failed")
            sys.exit(1)
    print("ok")
