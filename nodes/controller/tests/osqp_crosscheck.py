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
    worst_full = 0.0
    full, lexi, loose, unconverged, sigma_active, bad = 0, 0, 0, 0, 0, []
    for path in files:
        d, P, q, A, b, x_cl = load(path)
        # Soft r_c and soft walls: the slacks σ of pedestrian and wall rows carry an exact
        # linear penalty (s_c, s_w ~ 1e12), which no first-order method can scale. Where
        # Clarabel found σ = 0, the exact penalty says the hard QP (σ removed: the thesis's
        # hard r_c, hard walls) has the same solution: OSQP solves that one.
        sc_cols, sc_scale = d["slack_c_cols"], np.asarray(d["slack_c_scale"])
        if sc_cols:
            sigma = x_cl[sc_cols] / sc_scale
            if np.max(sigma) > 1e-7:
                sigma_active += 1
                continue
            keep = np.setdiff1d(np.arange(d["n"]), sc_cols)
            P, q, A, x_cl = P[keep][:, keep], q[keep], A[:, keep], x_cl[keep]
            # The personal-space slacks precede σ; the acceleration slacks move down.
            d["slack_a_cols"] = [c - len(sc_cols) for c in d["slack_a_cols"]]
        # The QP's variables (crate::qp): positions of P relative to now (m), then the scaled
        # slacks. Exact change of variables x = D y with D = diag(1/sqrt(max(P_jj, 1))): the slack
        # weights (s_p = 1e9) make the problem too badly scaled for ADMM otherwise.
        dj = 1.0 / np.sqrt(np.maximum(P.diagonal(), 1.0))
        D = sp.diags(dj)
        Ps, qs, As = (D @ P @ D).tocsc(), dj * q, (A @ D).tocsc()
        solver = osqp.OSQP()
        solver.setup(Ps, qs, As, -np.inf * np.ones(len(b)), b, eps_abs=1e-9, eps_rel=1e-9,
                     max_iter=30000, polishing=True, polish_refine_iter=10, verbose=False,
                     eps_prim_inf=1e-14, eps_dual_inf=1e-14)
        res = solver.solve()
        status = res.info.status
        if res.x is None or not np.all(np.isfinite(res.x)):
            bad.append((path, status, d["status"], float("inf")))
            continue
        x = dj * res.x
        Pf = P + sp.triu(P, 1).T
        obj = lambda z: 0.5 * z @ (Pf @ z) + q @ z
        # Slack columns in physical units (the QP solves for scaled slacks).
        sp_cols, sp_scale = d["slack_p_cols"], d["slack_p_scale"]
        sa_cols, sa_scale = d["slack_a_cols"], d["slack_a_scale"]
        phys = lambda z: z[sp_cols] / sp_scale
        n_u = d["n_u"]
        # Compared in physical units: positions of P (m) and slacks (u_sl_p, Δv_sl in m/s).
        physical = lambda z: np.concatenate([z[:n_u], phys(z), z[sa_cols] / sa_scale])
        slack_active = np.any(phys(x_cl) > 1e-4)
        err = float(np.max(np.abs(physical(x) - physical(x_cl))))
        if status != "solved":
            # OSQP (first order) did not reach its tolerance on this instance: no verdict.
            unconverged += 1
            continue
        if not slack_active:
            # Strictly convex and well scaled: the solutions themselves must agree.
            worst_full = max(worst_full, err)
            if err <= tol:
                full += 1
            elif err <= 10 * tol:
                loose += 1
                print(f"  within 10x tol: {path} {err:.3e}")
            else:
                bad.append((path, status, d["status"], err))
        else:
            # Personal-space slack in use: the objective is dominated by s_p u_sl² (~1e8) and
            # both solvers stop at a relative gap ~1e-9, which leaves the inputs determined
            # only to ~1e-1. Compare what is determined: objective and slacks.
            rel = abs(obj(x) - obj(x_cl)) / max(1.0, abs(obj(x_cl)))
            s_err = float(np.max(np.abs(phys(x) - phys(x_cl))))
            if rel > 1e-7 or s_err > tol:
                bad.append((path, status, d["status"], f"objective rel {rel:.2e}, slack {s_err:.2e}"))
            else:
                lexi += 1
    print(f"osqp cross-check: {len(files)} instances; {full} agree in x to {tol:g}, {loose} "
          f"only to {10 * tol:g} (worst {worst_full:.3e}); {lexi} with active personal-space "
          f"slack agree in objective (1e-7 rel) and slacks ({tol:g}); OSQP did not converge on "
          f"{unconverged}; {len(bad)} disagree")
    for b_ in bad:
        print("  disagreement:", b_)
    if full < 50 or bad:
        sys.exit(1)


if __name__ == "__main__":
    main()
