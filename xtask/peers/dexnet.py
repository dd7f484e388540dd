"""The Dex-Net grasp-quality code bundled in graspnetAPI, as a peer of fcgrasp's closure test.

graspnetAPI 1.2.11 (`pip install --no-deps graspnetAPI==1.2.11`, plus numpy, scipy, cvxopt and
pyhull) ships Dex-Net's `PointGraspMetrics3D` in `graspnetAPI/utils/dexnet/grasping/quality.py`.
Importing that module pulls in meshpy, trimesh, matplotlib and IPython, none of which the
closure code uses, so this module reads the file and compiles the methods it needs verbatim
(`grasp_matrix`, `force_closure_qp`, `ferrari_canny_L1`, `min_norm_vector_in_facet`) with
their own imports (numpy, cvxopt, pyhull, logging, sys, time). Nothing is re-implemented.

What they decide, on a wrench set W (k wrenches, the same numbers fcgrasp tests):
- `force_closure_qp`: 1 iff the minimum-norm point of conv(W), found by cvxopt's QP with a
  1e-10 regulariser, is shorter than `wrench_norm_thresh` = 1e-3 (an absolute threshold:
  "the origin is in the hull", boundary included).
- `ferrari_canny_L1`: the epsilon quality; positive iff the origin is in the hull (the same
  QP test) with more than 5 coefficients above 1e-4 ("interior"), and then the distance to
  the nearest facet of pyhull's hull. Form-closure is read as quality > 0.
"""

import ast
import importlib.util
import logging
import os
import sys
import time

import numpy as np

METHODS = ["grasp_matrix", "force_closure_qp", "ferrari_canny_L1", "min_norm_vector_in_facet"]


class Params(dict):
    """The `GraspQualityConfig` the methods read: a dict with attribute access."""

    def __getattr__(self, key):
        try:
            return self[key]
        except KeyError as e:
            raise AttributeError(key) from e


PARAMS = Params(torque_scaling=1.0, wrench_norm_thresh=1e-3, wrench_regularizer=1e-10)


def quality_source():
    """Path of graspnetAPI's quality.py, or None when the package is not installed."""
    spec = importlib.util.find_spec("graspnetAPI")
    if spec is None or not spec.submodule_search_locations:
        return None
    root = list(spec.submodule_search_locations)[0]
    path = os.path.join(root, "utils", "dexnet", "grasping", "quality.py")
    return path if os.path.exists(path) else None


def load():
    """The class with the four methods, or (None, reason)."""
    path = quality_source()
    if path is None:
        return None, "graspnetAPI is not installed"
    try:
        import cvxopt as cvx
        import pyhull.convex_hull as cvh
    except ImportError as e:
        return None, f"a dependency of Dex-Net's quality code is missing: {e}"
    with open(path) as f:
        tree = ast.parse(f.read(), filename=path)
    cls = next(
        (n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "PointGraspMetrics3D"),
        None,
    )
    if cls is None:
        return None, f"no PointGraspMetrics3D in {path}"
    body = [n for n in cls.body if isinstance(n, ast.FunctionDef) and n.name in METHODS]
    missing = set(METHODS) - {n.name for n in body}
    if missing:
        return None, f"{path} lacks {sorted(missing)}"
    module = ast.Module(body=[ast.ClassDef(
        name="PointGraspMetrics3D", bases=[], keywords=[], body=body, decorator_list=[],
        type_params=[],
    )], type_ignores=[])
    ast.fix_missing_locations(module)
    cvx.solvers.options["show_progress"] = False
    namespace = {"np": np, "cvx": cvx, "cvh": cvh, "logging": logging, "sys": sys,
                 "time": time, "plt": None, "Axes3D": None}
    exec(compile(module, path, "exec"), namespace)
    # Dex-Net logs a warning for every grasp whose origin is on the boundary.
    logging.getLogger().setLevel(logging.ERROR)
    return namespace["PointGraspMetrics3D"], None


def peers(metrics):
    """(name, verdict function, grasp limit) triples; a verdict function maps a k x 6 wrench
    array to a bool (None: it raised), the limit maps k to the grasps to test per case."""

    def split(w):
        return w[:, :3].T, w[:, 3:].T, np.zeros((3, len(w)))

    def qp(w):
        f, t, n = split(w)
        try:
            return bool(metrics.force_closure_qp(f, t, n, params=PARAMS))
        except (ValueError, ArithmeticError):
            return False

    def epsilon(w):
        f, t, n = split(w)
        try:
            return metrics.ferrari_canny_L1(f, t, n, params=PARAMS) > 0.0
        except Exception:  # pyhull or cvxopt failing on a flat hull: Dex-Net would crash
            return None

    # Grasps per case, by wrenches per grasp: the epsilon quality solves one QP per facet
    # of the hull, seconds for a 100-wrench grasp.
    return [
        ("Dex-Net force_closure_qp (cvxopt QP, origin in hull within 1e-3)", qp,
         lambda k: 32),
        ("Dex-Net ferrari_canny_L1 > 0 (QP per pyhull facet, epsilon quality)", epsilon,
         lambda k: 32 if k <= 7 else 4),
    ]


def version():
    try:
        from importlib.metadata import version as v
        return f"graspnetAPI {v('graspnetAPI')}, cvxopt {v('cvxopt')}, pyhull {v('pyhull')}"
    except Exception:
        return "graspnetAPI (version unknown)"
