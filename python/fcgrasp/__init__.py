"""fcgrasp: complete, certified form-closure grasp synthesis on 3-D objects.

An object is a set of surface points with outward normals; a grasp is one point index
per finger. ``Object.check`` runs Liu's ray-shooting closure test with its certificate,
``Object.plan`` the complete search (with the epsilon quality). Every dict has the keys of
the ``fcgrasp`` command's JSON, and every keyword argument is the command's flag of the
same name (``time_limit=10`` is ``--time-limit 10``), with the same defaults and checks.

>>> import fcgrasp
>>> sphere = fcgrasp.builtin("sphere")
>>> len(sphere)
800
>>> plan = sphere.plan(friction=0.5, seed=7, objective="first")
>>> plan["status"], len(plan["grasp"])
('form_closure', 3)
>>> sphere.check(plan["grasp"], friction=0.5)["form_closure"]
True

``python -m fcgrasp.ray MANIFEST --out RESULTS`` runs a ``fcgrasp batch`` manifest on a
Ray cluster (docs/scaling.md).
"""

from ._fcgrasp import Object, __version__, builtin, load

__all__ = ["Object", "builtin", "load", "__version__"]
