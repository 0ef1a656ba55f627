"""Generates the small fixture files under tests/data/ (run once, output committed).

    python3 tests/data/generate_fixtures.py

Needs numpy and scipy. Good files come from numpy/scipy themselves (so the Rust
readers are checked against the real writers); bad files are cut, patched or typed
by hand. The tests in tests/io_*.rs list what each bad file must be rejected for.
"""
import io
import os
import struct
import zipfile

import numpy as np
import scipy.io
import scipy.sparse as sp

ROOT = os.path.dirname(os.path.abspath(__file__))


def out(folder, name, data):
    os.makedirs(os.path.join(ROOT, folder), exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(os.path.join(ROOT, folder, name), mode) as f:
        f.write(data)


def npy(a, version=None):
    b = io.BytesIO()
    if version is None:
        np.save(b, a, allow_pickle=False)
    else:
        np.lib.format.write_array(b, a, version=version, allow_pickle=False)
    return b.getvalue()


def raw_npy(header, body=b"", major=1):
    """A .npy file with a hand-written header dict (padded to 64 bytes)."""
    pre = 10 if major == 1 else 12
    h = header.encode("latin1")
    pad = (64 - (pre + len(h) + 1) % 64) % 64
    h = h + b" " * pad + b"\n"
    size = struct.pack("<H", len(h)) if major == 1 else struct.pack("<I", len(h))
    return b"\x93NUMPY" + bytes([major, 0]) + size + h + body


# ---------------------------------------------------------------- good .npy (numpy)
special = np.array([0.0, -0.0, 1.5, -2.25, np.inf, -np.inf, 5e-324, 1.7976931348623157e308,
                    np.pi, 1e-300, 123456789.125, -1.0], dtype="<f8").reshape(3, 4)
out("npy", "f8_3x4_v1.npy", npy(special))
out("npy", "f8_3x4_v2.npy", npy(special, version=(2, 0)))
out("npy", "f8_3x4_v3.npy", npy(special, version=(3, 0)))
out("npy", "f4_5.npy", npy(np.array([0.1, -0.5, 3.0, 1e-30, 65504.0], dtype="<f4")))
out("npy", "f8_0d.npy", npy(np.float64(2.5)))
out("npy", "f8_2x0.npy", npy(np.zeros((2, 0))))
out("npy", "i4_4.npy", npy(np.array([0, -1, 2**31 - 1, -2**31], dtype="<i4")))
out("npy", "i8_3.npy", npy(np.array([0, -1, 2**62], dtype="<i8")))
out("npy", "u4_3.npy", npy(np.array([0, 1, 2**32 - 1], dtype="<u4")))
out("npy", "s3_0d.npy", npy(np.array(b"csr")))
out("npy", "b1_3.npy", npy(np.array([True, False, True])))
# fortran_order True is harmless for 1-D data: accepted.
out("npy", "f8_3_fortran_1d.npy",
    raw_npy("{'descr': '<f8', 'fortran_order': True, 'shape': (3,), }",
            np.array([1.0, 2.0, 3.0]).tobytes()))

# ---------------------------------------------------------------- bad .npy
good = npy(np.arange(10.0))
out("bad_npy", "empty.npy", b"")
out("bad_npy", "short_magic.npy", b"\x93NUM")
out("bad_npy", "wrong_magic.npy", b"this is a text file, not an array\n")
out("bad_npy", "bad_version.npy", b"\x93NUMPY\x04\x00" + good[8:])
out("bad_npy", "truncated_preamble.npy", good[:9])
out("bad_npy", "truncated_header.npy", good[:40])
out("bad_npy", "truncated_data.npy", good[:-8])
out("bad_npy", "trailing_data.npy", good + b"\x00" * 8)
out("bad_npy", "big_endian.npy", npy(np.arange(4.0).astype(">f8")))
out("bad_npy", "fortran_order.npy", npy(np.asfortranarray(np.arange(6.0).reshape(2, 3))))
out("bad_npy", "int_dtype.npy", npy(np.arange(4, dtype="<i8")))
out("bad_npy", "complex_dtype.npy", npy(np.arange(3, dtype="<c16")))
out("bad_npy", "structured.npy", npy(np.zeros(2, dtype=[("a", "<f8"), ("b", "<i4")])))
out("bad_npy", "huge_shape.npy",
    raw_npy("{'descr': '<f8', 'fortran_order': False, 'shape': (1099511627776, 1048576), }",
            b"\x00" * 16))
out("bad_npy", "overflow_shape.npy",
    raw_npy("{'descr': '<f8', 'fortran_order': False, 'shape': "
            "(9223372036854775807, 9223372036854775807), }"))
out("bad_npy", "huge_header_len.npy", b"\x93NUMPY\x02\x00" + struct.pack("<I", 0xFFFFFFF0)
    + b"{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }\n")
out("bad_npy", "bad_syntax.npy",
    raw_npy("{'descr': '<f8', 'fortran_order': False, 'shape': (3, }", b"\x00" * 24))
out("bad_npy", "missing_shape.npy", raw_npy("{'descr': '<f8', 'fortran_order': False, }",
                                             b"\x00" * 8))
out("bad_npy", "negative_shape.npy",
    raw_npy("{'descr': '<f8', 'fortran_order': False, 'shape': (-3,), }"))
out("bad_npy", "non_ascii_header.npy",
    raw_npy("{'descr': '<f8', 'fortran_order': False, 'shape': (1,), 'n\xe9': 1, }",
            b"\x00" * 8))

# ---------------------------------------------------------------- .mtx
m = sp.csr_matrix(np.array([[1.5, 0, 0, -2.0], [0, 0, 0, 0], [0, 3.25, 1e-300, 0]]))
b = io.BytesIO()
scipy.io.mmwrite(b, m)
out("mtx", "scipy_written.mtx", b.getvalue())
out("mtx", "symmetric.mtx", "%%MatrixMarket matrix coordinate real symmetric\n"
    "% lower triangle only\n3 3 3\n1 1 2.0\n3 1 -1.5\n2 2 4e-3\n")
out("mtx", "skew_symmetric.mtx", "%%MatrixMarket matrix coordinate real skew-symmetric\n"
    "2 2 1\n2 1 3.0\n")

H = "%%MatrixMarket matrix coordinate real general\n"
out("bad_mtx", "empty.mtx", "")
out("bad_mtx", "not_matrix_market.mtx", "1 2 3\n4 5 6\n")
b = io.BytesIO()
scipy.io.mmwrite(b, np.array([[1.0, 2.0], [3.0, 4.0]]))
out("bad_mtx", "array_format.mtx", b.getvalue())
out("bad_mtx", "complex_field.mtx",
    "%%MatrixMarket matrix coordinate complex general\n1 1 1\n1 1 1.0 2.0\n")
out("bad_mtx", "integer_field.mtx", "%%MatrixMarket matrix coordinate integer general\n1 1 1\n1 1 3\n")
out("bad_mtx", "pattern_field.mtx", "%%MatrixMarket matrix coordinate pattern general\n1 1 1\n1 1\n")
out("bad_mtx", "header_only.mtx", H + "% a comment, then nothing\n")
out("bad_mtx", "bad_size_line.mtx", H + "3 three 2\n1 1 1.0\n2 2 1.0\n")
out("bad_mtx", "huge_entry_count.mtx", H + "3 3 1000000000000\n1 1 1.0\n2 2 1.0\n")
out("bad_mtx", "truncated.mtx", H + "3 3 5\n1 1 1.0\n2 2 1.0\n3 3 1.0\n")
out("bad_mtx", "extra_entries.mtx", H + "3 3 1\n1 1 1.0\n2 2 1.0\n")
out("bad_mtx", "row_out_of_range.mtx", H + "3 3 2\n1 1 1.0\n4 1 1.0\n")
out("bad_mtx", "zero_index.mtx", H + "3 3 1\n0 1 1.0\n")
out("bad_mtx", "nan_value.mtx", H + "3 3 1\n1 1 nan\n")
out("bad_mtx", "bad_value.mtx", H + "3 3 1\n1 1 one\n")
out("bad_mtx", "too_many_fields.mtx", H + "3 3 1\n1 1 1.0 2.0\n")
out("bad_mtx", "huge_dims.mtx", H + "3 8589934592 1\n1 1 1.0\n")
out("bad_mtx", "skew_diagonal.mtx",
    "%%MatrixMarket matrix coordinate real skew-symmetric\n2 2 1\n1 1 3.0\n")

# ---------------------------------------------------------------- particles
out("particles", "with_header.csv", "x,y,volume\n0.0,0.0,0.25\n0.5,-1e-3,0.25\n1.5,2.0,0.5\n")
out("particles", "comments_spaces.csv",
    "# particles of a 2-D test\n\n  0.0   0.0 # origin\n0.5\t1.0\n# trailing comment\n")
out("particles", "table.npy", npy(np.array([[0.0, 1.0, 0.5], [2.0, 3.0, 0.5]])))
out("particles", "coords_only.npy", npy(np.array([[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]])))

out("bad_particles", "empty.csv", "")
out("bad_particles", "comments_only.csv", "# nothing here\n\n# still nothing\n")
out("bad_particles", "header_only.csv", "x,y,volume\n")
out("bad_particles", "inconsistent_columns.csv", "0,0,1\n1,1,1\n2,2\n")
out("bad_particles", "wrong_column_count.csv", "0,0,1,7\n")
out("bad_particles", "header_mismatch.csv", "x,y\n0,0,1\n")
out("bad_particles", "not_a_number.csv", "x,y,volume\n0,0,1\n1,oops,1\n")
out("bad_particles", "empty_field.csv", "0,,1\n")
out("bad_particles", "nan_coordinate.csv", "0,0,1\nnan,1,1\n")
out("bad_particles", "inf_coordinate.csv", "0,inf,1\n")
out("bad_particles", "negative_volume.csv", "0,0,1\n1,1,-0.5\n")
out("bad_particles", "zero_volume.csv", "0,0,0\n")
out("bad_particles", "no_volume.csv", "0,0\n1,1\n")
out("bad_particles", "wrong_shape.npy", npy(np.zeros((3, 4))))
out("bad_particles", "zero_rows.npy", npy(np.zeros((0, 3))))
out("bad_particles", "nan_row.npy", npy(np.array([[0.0, 0.0, 1.0], [np.nan, 0.0, 1.0]])))
out("bad_particles", "negative_volume.npy", npy(np.array([[0.0, 0.0, -1.0]])))
print("fixtures written under", ROOT)
