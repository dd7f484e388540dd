"""Python peers of fcgrasp's closure test, run by `cargo xtask bench`.

usage: peers.py IN.json OUT.json

IN: {"batches": B, "cases": [{"label", "grasps": [[[6 floats] ...] ...], "ours": [bool]}]}
OUT: {"versions": str, "cases": [{"label", "grasps", "peers": [{"name", "batch_s": [s],
      "disagreements": [{"tolerance", "count"}]}]}]}

Peers:
- linprog: scipy.optimize.linprog (HiGHS) on the ray-shooting LP of Liu's test,
  max t.x s.t. (w_i - P).x <= 1 with t = -P; form-closure iff rank W = 6 and z < 1 - 1e-9.
- qhull: scipy.spatial.ConvexHull of the wrenches (GraspIt!'s epsilon quality, Dex-Net's
  hull test): form-closure iff min over facets of -offset > tol (the origin strictly inside).
- Dex-Net's own quality code from graspnetAPI, when installed (dexnet.py).
"""

import json
import sys
import time

import numpy as np
import scipy

import dexnet
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

RANK_TOL = 1e-6  # relative to ||W||_F, as fcgrasp's DEFAULT_RANK_TOLERANCE
BOUNDARY_TOL = 1e-9  # as fcgrasp's DEFAULT_BOUNDARY_TOLERANCE
HULL_TOLS = [0.0, 1e-9, 1e-6, 1e-3]


def rank6(w):
    s = np.linalg.svd(w, compute_uv=False)
    return len(s) >= 6 and s[5] > RANK_TOL * np.linalg.norm(w)


def lp_verdict(w):
    if not rank6(w):
        return False
    p = w.mean(axis=0)
    if not np.any(p):
        return True
    a = w - p
    res = linprog(p, A_ub=a, b_ub=np.ones(len(w)), bounds=[(None, None)] * 6, method="highs")
    if res.status == 3:  # unbounded: O is off the affine hull
        return False
    if res.status != 0:
        return False
    z = -res.fun
    return z < 1.0 - BOUNDARY_TOL


def hull_margin(w):
    try:
        h = ConvexHull(w)
    except (QhullError, ValueError):
        return -np.inf
    return float(np.min(-h.equations[:, -1]))


def timed(fn, grasps, batches):
    out = [fn(g) for g in grasps]
    times = []
    for _ in range(batches):
        t = time.perf_counter()
        for g in grasps:
            fn(g)
        times.append((time.perf_counter() - t) / len(grasps))
    return out, times


def main():
    src, dst = sys.argv[1], sys.argv[2]
    with open(src) as f:
        data = json.load(f)
    batches = int(data.get("batches", 5))
    metrics, why = dexnet.load()
    dex_peers = dexnet.peers(metrics) if metrics is not None else []
    cases = []
    for c in data["cases"]:
        grasps = [np.asarray(g, dtype=float) for g in c["grasps"]]
        ours = [bool(x) for x in c["ours"]]
        lp, lp_t = timed(lp_verdict, grasps, batches)
        margins, hull_t = timed(hull_margin, grasps, batches)
        peers = [
            {
                "name": "scipy linprog (HiGHS), ray shooting",
                "batch_s": lp_t,
                "disagreements": [
                    {
                        "tolerance": "boundary 1e-9, rank 1e-6",
                        "count": sum(a != b for a, b in zip(lp, ours)),
                    }
                ],
            },
            {
                "name": "scipy ConvexHull (qhull), origin inside",
                "batch_s": hull_t,
                "disagreements": [
                    {
                        "tolerance": f"tol {tol:g}",
                        "count": sum((m > tol) != o for m, o in zip(margins, ours)),
                    }
                    for tol in HULL_TOLS
                ],
            },
        ]
        for name, fn, limit in dex_peers:
            # One timed pass (Dex-Net's epsilon quality takes seconds per 100-wrench grasp):
            # each call's time is a sample.
            take = grasps[: limit(len(grasps[0]))]
            verdicts, t = [], []
            for g in take:
                start = time.perf_counter()
                verdicts.append(fn(g))
                t.append(time.perf_counter() - start)
            failed = sum(v is None for v in verdicts)
            says_fc = sum(bool(v) and not o for v, o in zip(verdicts, ours))
            says_not = sum(not v and o for v, o in zip(verdicts, ours))
            note = f", {failed} raised an error" if failed else ""
            peers.append(
                {
                    "name": name,
                    "grasps": len(take),
                    "batch_s": t,
                    "disagreements": [
                        {
                            "tolerance": "Dex-Net's settings"
                            + f" ({says_fc} form-closure where we say not, "
                            + f"{says_not} not where we say form-closure{note})",
                            "count": says_fc + says_not,
                        }
                    ],
                }
            )
        cases.append({"label": c["label"], "grasps": len(grasps), "peers": peers})
    versions = f"Python {sys.version.split()[0]}, numpy {np.__version__}, scipy {scipy.__version__}"
    versions += f"; {dexnet.version()}" if metrics is not None else ""
    notes = [] if metrics is not None else [f"Dex-Net quality code skipped: {why}"]
    with open(dst, "w") as f:
        json.dump({"versions": versions, "cases": cases, "notes": notes}, f)


if __name__ == "__main__":
    main()
