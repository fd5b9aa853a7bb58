"""Independent cross-check: solve every QP instance dumped by the Rust test again with OSQP
(tight tolerances, polished) and compare with Clarabel's solution.

usage: python osqp_crosscheck.py DIR [TOL]   (exit status 1 on any disagreement)
"""
import glob
import json
import sys

import numpy as np
import osqp
import scipy.sparse as sp


def load(path):
    with open(path) as f:
        d = json.load(f)
    n, m = d["n"], d["m"]
    P = sp.csc_matrix((d["P"]["vals"], (d["P"]["rows"], d["P"]["cols"])), shape=(n, n))
    A = sp.csc_matrix((d["A"]["vals"], (d["A"]["rows"], d["A"]["cols"])), shape=(m, n))
    return d, P, np.array(d["q"]), A, np.array(d["b"]), np.array(d["clarabel_x"])


def main():
    folder = sys.argv[1]
    tol = float(sys.argv[2]) if len(sys.argv) > 2 else 1e-4
    files = sorted(glob.glob(folder + "/*.json"))
    worst = 0.0
    bad = []
    for path in files:
        d, P, q, A, b, x_cl = load(path)
        solver = osqp.OSQP()
        solver.setup(P, q, A, -np.inf * np.ones(len(b)), b, eps_abs=1e-10, eps_rel=1e-10,
                     max_iter=400000, polishing=True, verbose=False)
        res = solver.solve()
        status = res.info.status
        if res.x is None or not np.all(np.isfinite(res.x)):
            bad.append((path, status, float("inf")))
            continue
        err = float(np.max(np.abs(res.x - x_cl)))
        worst = max(worst, err)
        if err > tol:
            bad.append((path, status, err))
    print(f"osqp cross-check: {len(files)} instances, worst |x_osqp - x_clarabel|_inf = {worst:.3e}")
    for b_ in bad:
        print("  disagreement:", b_)
    if len(files) == 0 or bad:
        sys.exit(1)


if __name__ == "__main__":
    main()
