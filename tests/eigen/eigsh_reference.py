#!/usr/bin/python3
"""Independent reference for tests/eigen and bench/eigen: the lowest eigenvalues
of K x = lambda M x by scipy.sparse.linalg.eigsh (ARPACK, shift-invert with a
SuperLU factorization).

usage: eigsh_reference.py DIR NEV SIGMA [REPEAT]
DIR holds K.{rows,cols,vals} and M.{...}: raw little-endian int32 rows, int32
columns and float64 values of the full (both triangles) coordinate lists, and
size.txt with the dimension. Prints one eigenvalue per line (repr), then, with
REPEAT, 'seconds: t1 t2 ...' for each repeated solve and 'maxrss_kb: N'.
"""
import resource
import sys
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla


def load(d, name, n):
    r = np.fromfile(f"{d}/{name}.rows", dtype="<i4")
    c = np.fromfile(f"{d}/{name}.cols", dtype="<i4")
    v = np.fromfile(f"{d}/{name}.vals", dtype="<f8")
    return sp.csc_matrix((v, (r, c)), shape=(n, n))


def main():
    d, nev, sigma = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    repeat = int(sys.argv[4]) if len(sys.argv) > 4 else 1
    n = int(open(f"{d}/size.txt").read())
    K, M = load(d, "K", n), load(d, "M", n)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        w = sla.eigsh(K, k=nev, M=M, sigma=sigma, which="LM", return_eigenvectors=True)[0]
        times.append(time.perf_counter() - t0)
    for x in sorted(w):
        print(repr(float(x)))
    if len(sys.argv) > 4:
        print("seconds:", " ".join(f"{t:.4f}" for t in times))
        print("maxrss_kb:", resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)


if __name__ == "__main__":
    main()
