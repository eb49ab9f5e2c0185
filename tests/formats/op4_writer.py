#!/usr/bin/python3
"""An OUTPUT4 writer independent of apex's C++ writer, for tests/formats/test_op4_dialects.cpp.

Written from the format descriptions (../shared/spec/algorithms.md "NASTRAN OUTPUT4", the MSC
ASCII sparse conventions and NASTRAN-95's mis/outpt4.f formats), not from apex's code:

  msc.op4   MSC/NX-style ASCII: 4I8,A8 header with the value format, 3I8 column records.
            Sparse columns (IROW = 0) count words, a double being two words; each string
            header is a line of its own (BIGMAT: "L+1 IROW", 2 words; otherwise
            IS = IROW + 65536 (L+1), 1 word) and the column's NW includes them.
  n95.op4   NASTRAN-95 ASCII: 1X,4I13,5X,2A4 header with the form negated; double columns
            1X,3I16 then 1X,8D16.9 (NW counts single-precision words: twice the numbers),
            single columns 1X,3I13 then 1X,10E13.6; a null column written as outpt4 does
            (IROW = 0 and leftover numbers); sparse strings as records (ICOL, -IROW, n);
            a closing record for column NCOL+1.
  mm/*.mtx  the model of n95.op4 as Matrix Market files for an apex-vs-apex stab comparison.
  reference.txt  every matrix as the numbers written: "name rows cols complex single", then
            "row col re im" lines (1-based, repr of the parsed decimal text).

Usage: op4_writer.py OUTDIR TYPSEC_DECK
"""
import math
import os
import re
import sys

import numpy as np


def fortran_e(v, digits, exp_char):
    """Fortran Ew.d / Dw.d: 0.ddddd form, two-digit exponent (three digits drop the letter)."""
    if v == 0.0:
        mant, e = 0.0, 0
    else:
        e = math.floor(math.log10(abs(v))) + 1
        mant = round(v / 10.0 ** e, digits)
        if abs(mant) >= 1.0:
            mant /= 10.0
            e += 1
    text = f"{mant:.{digits}f}"
    return text + (f"{exp_char}{e:+03d}" if abs(e) < 100 else f"{e:+04d}")


def runs_of(col):
    """Runs of consecutive nonzero rows: [(first_row_0based, values)]."""
    out = []
    for i, v in enumerate(col):
        if v == 0:
            continue
        if out and out[-1][0] + len(out[-1][1]) == i:
            out[-1][1].append(v)
        else:
            out.append((i, [v]))
    return out


def reals(vals, cplx):
    out = []
    for v in vals:
        out += [v.real, v.imag] if cplx else [v.real]
    return out


class Reference:
    def __init__(self):
        self.lines = []

    def add(self, name, a, cplx, single, printed):
        """printed: dict (r, c) -> value as the text written parses back."""
        self.lines.append(f"{name} {a.shape[0]} {a.shape[1]} {int(cplx)} {int(single)}")
        for (r, c), v in sorted(printed.items(), key=lambda t: (t[0][1], t[0][0])):
            v = complex(v)
            self.lines.append(f"{r + 1} {c + 1} {v.real!r} {v.imag!r}")


def parse_back(texts, cplx, single):
    nums = [float(t.replace("D", "E")) for t in texts]
    if single:
        nums = [float(np.float32(x)) for x in nums]
    if cplx:
        return [complex(nums[k], nums[k + 1]) for k in range(0, len(nums), 2)]
    return nums


# ------------------------------------------------------------------ MSC dialect

def msc_matrix(f, ref, name, a, form, sparse, bigmat, single=False):
    cplx = np.iscomplexobj(a)
    mtype = (3 if cplx else 1) if single else (4 if cplx else 2)
    rows, cols = a.shape
    per = 2 if cplx else 1
    wpr = 1 if single else 2  # words per real number
    width, digits, perline = (16, 9, 5) if single else (23, 16, 3)
    f.write(f"{cols:8d}{-rows if bigmat else rows:8d}{form:8d}{mtype:8d}{name:<8s}1P,{perline}E{width}.{digits}\n")
    printed = {}

    def values(vals):
        texts = [f"{x:{width}.{digits}E}" for x in reals(vals, cplx)]
        for k in range(0, len(texts), perline):
            f.write("".join(texts[k:k + perline]) + "\n")
        return parse_back(texts, cplx, single)

    for j in range(cols):
        rs = runs_of(a[:, j])
        if not rs:
            continue
        if not sparse:
            first, last = rs[0][0], rs[-1][0] + len(rs[-1][1]) - 1
            vals = list(a[first:last + 1, j])
            f.write(f"{j + 1:8d}{first + 1:8d}{per * len(vals):8d}\n")
            for k, v in enumerate(values(vals)):
                printed[(first + k, j)] = v
            continue
        hdr = 2 if bigmat else 1
        nw = sum(hdr + wpr * per * len(v) for _, v in rs)  # a double is two words
        f.write(f"{j + 1:8d}{0:8d}{nw:8d}\n")
        for r0, vals in rs:
            L = wpr * per * len(vals)
            if bigmat:
                f.write(f"{L + 1:8d}{r0 + 1:8d}\n")
            else:
                f.write(f"{r0 + 1 + 65536 * (L + 1):12d}\n")
            for k, v in enumerate(values(vals)):
                printed[(r0 + k, j)] = v
    f.write(f"{cols + 1:8d}{1:8d}{1:8d}\n{1.0:{width}.{digits}E}\n")
    ref.add(name, a, cplx, single, printed)


# ------------------------------------------------------------------ NASTRAN-95 dialect

def n95_matrix(f, ref, name, a, form, single, sparse=False, null_leftovers=False):
    cplx = np.iscomplexobj(a)
    mtype = (3 if cplx else 1) if single else (4 if cplx else 2)
    rows, cols = a.shape
    wpr = 1 if single else 2  # single-precision words per real
    iw, vw, vd, perline, ec = (13, 13, 6, 10, "E") if single else (16, 16, 9, 8, "D")
    f.write(" " + "".join(f"{x:13d}" for x in (cols, rows, -form, mtype)) + " " * 5 + f"{name:<8s}\n")
    printed = {}

    def record(k, i, n, nums, exp_char=ec):
        f.write(" " + "".join(f"{x:{iw}d}" for x in (k, i, n)) + "\n")
        texts = [f"{fortran_e(x, vd, exp_char):>{vw}s}" for x in nums]
        for q in range(0, len(texts), perline):
            f.write(" " + "".join(texts[q:q + perline]) + "\n")
        return texts

    last = [0.5, -0.25]
    for j in range(cols):
        rs = runs_of(a[:, j])
        if not rs:
            if null_leftovers:  # outpt4's null column: IROW 0 and the previous numbers again
                record(j + 1, 0, wpr * len(last), last)
            continue
        if sparse:
            for r0, vals in rs:
                nums = reals(vals, cplx)
                texts = record(j + 1, -(r0 + 1), len(nums), nums)
                for k, v in enumerate(parse_back(texts, cplx, single)):
                    printed[(r0 + k, j)] = v
            continue
        first, lastrow = rs[0][0], rs[-1][0] + len(rs[-1][1]) - 1
        nums = reals(list(a[first:lastrow + 1, j]), cplx)
        texts = record(j + 1, first + 1, wpr * len(nums), nums)
        for k, v in enumerate(parse_back(texts, cplx, single)):
            printed[(first + k, j)] = v
        last = nums
    record(cols + 1, 1, 1, [0.0], "E")  # outpt4 closes double matrices with E16.9 too
    ref.add(name, a, cplx, single, printed)


def typsec_tables(deck):
    """The 2x2 mass, stiffness and gaf blocks of demo/typsec.ax: {mid: complex matrix}."""
    text = open(deck).read()
    out = {}
    for m in re.finditer(r"\{\{\n(%%MatrixMarket[^\n]*)\n% mid: ([^\n]*)\n2 2\n(.*?)\}\}", text, re.S):
        nums = [float(x) for x in m.group(3).split()]
        if "complex" in m.group(1):
            vals = [complex(nums[k], nums[k + 1]) for k in range(0, len(nums), 2)]
        else:
            vals = nums
        out[m.group(2).strip()] = np.array(vals).reshape(2, 2, order="F")
    return out


def write_mm(path, mid, a):
    cplx = np.iscomplexobj(a)
    with open(path, "w") as f:
        f.write(f"%%MatrixMarket matrix array {'complex' if cplx else 'real'} general\n% mid: {mid}\n")
        f.write(f"{a.shape[0]} {a.shape[1]}\n")
        for v in a.flatten(order="F"):
            f.write(f"{v.real!r} {v.imag!r}\n" if cplx else f"{v.real!r}\n")


def main():
    out, deck = sys.argv[1], sys.argv[2]
    os.makedirs(os.path.join(out, "mm"), exist_ok=True)
    rng = np.random.default_rng(20261216)
    ref = Reference()

    # MSC dialect: sparse BIGMAT and non-BIGMAT, real and complex, and a dense matrix.
    def sprand(m, n, density, cplx):
        a = rng.standard_normal((m, n)) * (rng.random((m, n)) < density)
        a[0, 0] = 0.0
        a[2:4, 1] = [1.5, -2.5e-7]  # a run of two rows
        if cplx:
            a = a + 1j * rng.standard_normal((m, n)) * (a != 0)
        return a

    with open(os.path.join(out, "msc.op4"), "w") as f:
        msc_matrix(f, ref, "SPB", sprand(9, 4, 0.5, False), 2, sparse=True, bigmat=True)
        msc_matrix(f, ref, "SPBC", sprand(6, 5, 0.6, True), 2, sparse=True, bigmat=True)
        msc_matrix(f, ref, "SPN", sprand(8, 3, 0.5, False), 2, sparse=True, bigmat=False)
        msc_matrix(f, ref, "SPNC", sprand(5, 5, 0.5, True), 1, sparse=True, bigmat=False)
        msc_matrix(f, ref, "DNS", rng.standard_normal((3, 2)), 2, sparse=False, bigmat=False)
        msc_matrix(f, ref, "SPS", sprand(6, 3, 0.5, False), 2, sparse=True, bigmat=False, single=True)
        msc_matrix(f, ref, "SPSC", sprand(4, 3, 0.6, True), 2, sparse=True, bigmat=True, single=True)

    # NASTRAN-95 dialect: a 3-mode model (typsec's plunge/pitch section plus an uncoupled
    # third mode) with QHHL 3 x 9 = three 3x3 blocks side by side, and format corner cases.
    t = typsec_tables(deck)
    rfis = ["0.005555555556", "0.01111111111", "0.01666666667"]
    M = np.zeros((3, 3)); K = np.zeros((3, 3))
    M[:2, :2] = t["mass"].real; K[:2, :2] = t["stif"].real
    M[2, 2] = 0.01; K[2, 2] = 0.01 * (2 * math.pi * 15.0) ** 2
    blocks = []
    for r in rfis:
        q = np.zeros((3, 3), complex)
        q[:2, :2] = t["genforce,rfr=0,rfi=" + r]
        q[2, 2] = 0.5 * q[0, 0]
        blocks.append(q)
    Q = np.hstack(blocks)
    with open(os.path.join(out, "n95.op4"), "w") as f:
        n95_matrix(f, ref, "KHH", K, 6, single=False)
        n95_matrix(f, ref, "MHH", M, 6, single=False)
        n95_matrix(f, ref, "QHHL", Q, 2, single=False)
        nul = np.array([[1.25e-3, 0.0, -7.5], [0.0, 0.0, 2.0e5]])
        n95_matrix(f, ref, "NULLCOL", nul, 2, single=False, null_leftovers=True)
        n95_matrix(f, ref, "SGL", np.array([[-1.5e-3, 2.0], [3.25e2, -4.0e-12]]), 2, single=True)
        n95_matrix(f, ref, "SGLC", np.array([[1 - 2j, 0.0], [0.5j, -3.0 + 0.125j]]), 1, single=True)
        n95_matrix(f, ref, "SPRS", sprand(7, 3, 0.5, False), 2, single=False, sparse=True)
    with open(os.path.join(out, "reference.txt"), "w") as f:
        f.write("\n".join(ref.lines) + "\n")

    # The same model for apex through Matrix Market, written from the numbers n95.op4 prints.
    def printed(name):
        lines = ref.lines
        k = next(i for i, l in enumerate(lines) if l.split()[0] == name)
        _, r, c, cp, _ = lines[k].split()
        a = np.zeros((int(r), int(c)), complex)
        for l in lines[k + 1:]:
            p = l.split()
            if len(p) == 5:
                break
            a[int(p[0]) - 1, int(p[1]) - 1] = complex(float(p[2]), float(p[3]))
        return a if cp == "1" else a.real
    write_mm(os.path.join(out, "mm", "mass.mtx"), "mmmass", printed("MHH"))
    write_mm(os.path.join(out, "mm", "stif.mtx"), "mmstif", printed("KHH"))
    q = printed("QHHL")
    for j, r in enumerate(rfis):
        write_mm(os.path.join(out, "mm", f"gaf{j}.mtx"), f"mmgaf,rfi={r}", q[:, 3 * j:3 * j + 3])


if __name__ == "__main__":
    main()
