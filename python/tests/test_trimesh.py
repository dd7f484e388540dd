"""Objects from trimesh meshes."""

import os

import numpy as np
import pytest

import fcgrasp

if os.environ.get("CI"):
    import trimesh  # CI installs it: a missing trimesh is a failure there
else:
    trimesh = pytest.importorskip("trimesh")


def test_a_trimesh_becomes_an_object_with_its_vertices_and_faces():
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=0.05)
    obj = fcgrasp.Object.from_trimesh(mesh)
    assert len(obj) == len(mesh.vertices)
    assert "closed mesh" in repr(obj)
    # The normals come from the winding: outward on a sphere about the origin.
    assert np.allclose(obj.normals, mesh.vertices / np.linalg.norm(mesh.vertices, axis=1)[:, None], atol=0.05)
    same = fcgrasp.Object(mesh.vertices, faces=mesh.faces)
    assert np.array_equal(same.points, obj.points)
    plan = obj.plan(friction=0.5, seed=2)
    assert plan["status"] == "form_closure"
    assert plan["quality"]["epsilon_l1"] > 0


def test_a_trimesh_can_be_resampled():
    box = trimesh.creation.box(extents=(0.1, 0.06, 0.04))
    obj = fcgrasp.Object.from_trimesh(box, points=600, seed=4, com="mesh")
    assert len(obj) == 600
    again = fcgrasp.Object.from_trimesh(box, points=600, seed=4, com="mesh")
    assert np.array_equal(obj.points, again.points)
    plan = obj.plan(fingers=4, friction=0.5, seed=1)
    assert plan["status"] == "form_closure"
