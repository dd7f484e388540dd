"""Python peers of fcgrasp's L1 epsilon (Ferrari-Canny Q1), run by `cargo xtask bench quality`.

usage: quality.py IN.json OUT.json

IN: {"batches": B, "sets": [{"label", "grasps": [[[6 floats] ...] ...], "time": bool,
     "dexnet_calls": k}]}
OUT: {"versions": str, "notes": [str], "sets": [{"label", "hull": [value or null],
      "hull_batch_s": [s], "dexnet": [value or null], "dexnet_s": [s]}]}

Every grasp is the k x 6 array of its primitive wrenches, in fcgrasp's quality convention
(w = (f, (r x f) / rho), cone edges not normalised), handed to both peers as is.

- The scipy route (GraspIt!'s epsilon quality): `scipy.spatial.ConvexHull(W)` (qhull, the
  default options) and then max(0, min over facets of -offset), the distance from the origin
  to the nearest facet hyperplane, clamped at 0; `peers.hull_margin` computes the minimum
  (a qhull error gives null here). Timed as peers.py times it (`peers.timed`: one untimed
  pass, then B passes over the grasps; each pass's mean time per call is a sample), only on
  the sets with "time"; the other sets are computed once.
- Dex-Net's `PointGraspMetrics3D.ferrari_canny_L1` from graspnetAPI, compiled verbatim from
  the installed file by `dexnet.load()` and called as dexnet.py calls it (forces and torques
  split off the wrench set, zero normals, `dexnet.PARAMS`: torque_scaling 1, so the
  torques are the ones given), on the first `dexnet_calls` grasps of each set, each call
  timed on its own (one pass, as peers.py times Dex-Net: a call takes seconds on 80
  wrenches). An exception gives null.
"""

import json
import sys
import time

import numpy as np
import scipy

import dexnet
import peers


def scipy_epsilon(w):
    """max(0, min(-offset)) of qhull's facets; None when qhull fails."""
    m = peers.hull_margin(w)
    return None if m == -np.inf else max(0.0, m)


def dexnet_epsilon(metrics, w):
    """Dex-Net's ferrari_canny_L1 of the wrench set w (k x 6), as dexnet.peers calls it."""
    forces, torques, normals = w[:, :3].T, w[:, 3:].T, np.zeros((3, len(w)))
    try:
        return float(metrics.ferrari_canny_L1(forces, torques, normals, params=dexnet.PARAMS))
    except Exception:  # pyhull or cvxopt failing on a flat hull
        return None


def main():
    src, dst = sys.argv[1], sys.argv[2]
    with open(src) as f:
        data = json.load(f)
    batches = int(data.get("batches", 5))
    metrics, why = dexnet.load()
    notes = [] if metrics is not None else [f"Dex-Net quality code skipped: {why}"]
    warm = metrics is None
    out = []
    for s in data["sets"]:
        grasps = [np.asarray(g, dtype=float) for g in s["grasps"]]
        entry = {"label": s["label"]}
        if s.get("time"):
            values, t = peers.timed(scipy_epsilon, grasps, batches)
            entry["hull_batch_s"] = t
        else:
            values = [scipy_epsilon(g) for g in grasps]
        entry["hull"] = values
        calls = int(s.get("dexnet_calls", 0))
        if metrics is not None and calls > 0:
            if not warm:
                # One untimed call first: cvxopt's and pyhull's first calls pay for loading.
                dexnet_epsilon(metrics, grasps[0])
                warm = True
            dex, t = [], []
            for g in grasps[:calls]:
                start = time.perf_counter()
                dex.append(dexnet_epsilon(metrics, g))
                t.append(time.perf_counter() - start)
            entry["dexnet"] = dex
            entry["dexnet_s"] = t
        out.append(entry)
    versions = f"Python {sys.version.split()[0]}, numpy {np.__version__}, scipy {scipy.__version__}"
    versions += f"; {dexnet.version()}" if metrics is not None else ""
    with open(dst, "w") as f:
        json.dump({"versions": versions, "sets": out, "notes": notes}, f)


if __name__ == "__main__":
    main()
