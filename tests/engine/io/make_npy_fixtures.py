"""Writes .npy/.npz files in every variant numpy produces, for npy_numpy_test.cpp.

Usage: python3 make_npy_fixtures.py OUT_DIR
Element values follow formulas the C++ test checks (arange, fixed strings).
"""
import os
import sys

import numpy as np

out = sys.argv[1]
os.makedirs(out, exist_ok=True)


def save(name, arr, version=None):
    with open(os.path.join(out, name), "wb") as f:
        np.lib.format.write_array(f, arr, version=version, allow_pickle=True)


base = np.arange(12).reshape(3, 4)
for dt in ["<f8", "<f4", "<f2", "<i8", "<i4", "<i2", "|i1", "<u8", "<u4", "<u2", "|u1", ">f8", ">i4", ">u2"]:
    save("arange_%s.npy" % dt.replace("<", "le_").replace(">", "be_").replace("|", "na_"), base.astype(dt))
save("bool.npy", np.array([True, False, True]))
save("fortran.npy", np.asfortranarray(np.arange(24, dtype="<f8").reshape(2, 3, 4)))
save("fortran_i4.npy", np.asfortranarray(np.arange(6, dtype="<i4").reshape(2, 3)))
save("v2.npy", base.astype("<f8"), version=(2, 0))
save("v3.npy", base.astype("<f8"), version=(3, 0))
save("unicode.npy", np.array(["ab", "xyz", "\u00e9t\u00e9"], dtype="<U4"))
save("bytes.npy", np.array([b"abc", b"defghij"], dtype="|S7"))
save("scalar_string.npy", np.array("female"))
save("scalar_bytes.npy", np.array(b"male"))
save("scalar_float.npy", np.array(3.5))
save("empty.npy", np.zeros((0, 3)))
save("object.npy", np.array([{"a": 1}, None], dtype=object))

arrays = dict(
    poses=np.arange(2 * 156, dtype="<f8").reshape(2, 156) * 0.001,
    trans=np.arange(6, dtype="<f4").reshape(2, 3),
    betas=np.arange(16, dtype="<f8"),
    gender=np.array("male"),
    mocap_framerate=np.array(120.0),
    dmpls=np.zeros((2, 8)),
    obj=np.array([{"x": 1}], dtype=object),
)
np.savez(os.path.join(out, "stored.npz"), **arrays)
np.savez_compressed(os.path.join(out, "compressed.npz"), **arrays)
print("ok")
