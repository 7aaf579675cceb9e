#!/usr/bin/env python3
"""A plain Python Pinkall–Polthier step (Polthier Algorithm 55), the reference for
benches/pp_step_vs_python.sh.

One step maps M_i to M_{i+1} = F_i(M_i), the discrete harmonic map on the metric of M_i with the
boundary held: with L = -igl.cotmatrix(V, F) (the PSD stiffness of Polthier eq. (2.7)-(2.8)),
interior vertices I and boundary vertices B,

    L_II x_I = -L_IB x_B   for each of the coordinates x, y, z,

solved with CHOLMOD (scikit-sparse). Two variants are timed:
  full   : cotmatrix + slicing + cholesky (symbolic analysis and numeric factorisation) + solve
  reuse  : the same, with the symbolic analysis done once per mesh (cholesky_inplace), as
           plateau's step does
Usage: pp_step_python.py MESH.obj [WARM] [REPS]. Like the plateau example `pp_step`, it takes WARM
steps from the mesh (printing the area after each, to check the two against each other) and then
times REPS steps from that iterate. Prints one JSON object.
"""
import json
import os
import sys
import time
from importlib.metadata import version

import igl
import numpy as np
from sksparse.cholmod import analyze, cholesky


def read_obj(path):
    v, f = [], []
    with open(path) as fh:
        for line in fh:
            if line.startswith("v "):
                v.append(line.split()[1:4])
            elif line.startswith("f "):
                f.append([int(t.split("/")[0]) for t in line.split()[1:4]])
    return np.array(v, dtype=np.float64), np.array(f, dtype=np.int64) - 1


def area(V, F):
    return 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1).sum()


class Step:
    def __init__(self, V, F):
        self.F = F
        bf = igl.boundary_facets(F)
        bf = bf[0] if isinstance(bf, tuple) else bf  # libigl >= 2.5 also returns face indices
        b = np.unique(bf.ravel())
        self.B = b
        mask = np.ones(len(V), dtype=bool)
        mask[b] = False
        self.I = np.flatnonzero(mask)
        self.factor = None
        self.times = {}

    def blocks(self, V):
        L = -igl.cotmatrix(V, self.F)  # libigl's cotmatrix is NSD; the stiffness is its negative
        L = L.tocsc()
        LII = L[self.I][:, self.I].tocsc()
        LIB = L[self.I][:, self.B]
        return LII, LIB

    def __call__(self, V, reuse):
        t0 = time.perf_counter()
        LII, LIB = self.blocks(V)
        rhs = -(LIB @ V[self.B])
        t1 = time.perf_counter()
        if reuse:
            if self.factor is None:
                self.factor = analyze(LII, mode="supernodal")
            self.factor.cholesky_inplace(LII)
            f = self.factor
        else:
            f = cholesky(LII, mode="supernodal")
        t2 = time.perf_counter()
        X = f(rhs)
        t3 = time.perf_counter()
        W = V.copy()
        W[self.I] = X
        self.times = {"assemble_s": t1 - t0, "factor_s": t2 - t1, "solve_s": t3 - t2, "step_s": t3 - t0}
        return W


def main():
    path = sys.argv[1]
    warm = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    reps = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    V, F = read_obj(path)
    step = Step(V, F)
    areas = []
    for _ in range(warm):
        V = step(V, reuse=True)
        areas.append(area(V, F))
    out = {"impl": "python", "vertices": len(V), "libigl": version("libigl"),
           "scikit-sparse": version("scikit-sparse"),
           "areas": [f"{a:.17e}" for a in areas], "reps": reps,
           "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS")}
    rows = {False: [], True: []}
    for _ in range(reps):
        for reuse in (False, True):  # interleaved, so a change of machine load hits both alike
            step(V, reuse)
            rows[reuse].append(step.times)
    for reuse, rs in rows.items():
        k = "reuse" if reuse else "full"
        for key in rs[0]:
            out[f"{k}_{key}"] = round(float(np.median([r[key] for r in rs])), 6)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
