"""The Python API: objects, check, check_many, plan, and their errors."""

import numpy as np
import pytest

import fcgrasp
from conftest import FIXTURES, without_timing


@pytest.fixture(scope="module")
def sphere():
    return fcgrasp.builtin("sphere")


@pytest.fixture(scope="module")
def airfoil():
    return fcgrasp.load(FIXTURES / "airfoil.ply")


def test_objects_expose_points_normals_and_frame(sphere):
    assert len(sphere) == 800
    assert sphere.points.shape == (800, 3) and sphere.points.dtype == np.float64
    assert np.allclose(np.linalg.norm(sphere.normals, axis=1), 1.0)
    assert sphere.center_of_mass == [0.0, 0.0, 0.0]
    assert "800 points" in repr(sphere)


def test_plan_gives_the_commands_answer_for_the_same_seed(cli_json):
    for seed in (0, 7):
        # The command's --seed seeds both the built-in object's grid and the search.
        py = fcgrasp.builtin("sphere", seed=seed).plan(friction=0.5, seed=seed)
        rust = cli_json("plan", "builtin:sphere", "--friction", 0.5, "--seed", seed, "--json")
        assert without_timing(py) == without_timing(rust)
        assert py["status"] == "form_closure"


def test_plan_settings_are_the_commands_flags(airfoil, cli_json):
    py = airfoil.plan(
        fingers=4, friction=0.5, cone_sides=6, method="local", heuristic="po-pq", objective="first",
        seed=3, no_trace=True,
    )
    rust = cli_json(
        "plan", FIXTURES / "airfoil.ply", "--fingers", 4, "--friction", 0.5, "--cone-sides", 6,
        "--method", "local", "--heuristic", "po-pq", "--objective", "first", "--seed", 3, "--no-trace", "--json",
    )
    assert without_timing(py) == without_timing(rust)
    assert "trace" not in py or not py["trace"]


def test_hand_plans_are_the_commands_collision_aware_plans(cli_json):
    # The bulb's closed solid and a mesh file's faces are what the command checks the
    # hand's links against; the plan carries the palm and the link points.
    py = fcgrasp.builtin("bulb").plan(friction=0.3, hand="yaskawa", no_trace=True)
    rust = cli_json("plan", "builtin:bulb", "--friction", 0.3, "--hand", "yaskawa", "--no-trace", "--json")
    assert without_timing(py) == without_timing(rust)
    assert py["hand"]["collisions"] is True and len(py["hand"]["link_points"]) == 5
    # The written bulb is an open mesh (its poles' faces only carry neighbour edges).
    py = fcgrasp.load(FIXTURES / "bulb.ply").plan(friction=0.3, hand="yaskawa", no_trace=True, seed=2)
    rust = cli_json(
        "plan", FIXTURES / "bulb.ply", "--friction", 0.3, "--hand", "yaskawa", "--no-trace", "--seed", 2, "--json",
    )
    assert without_timing(py) == without_timing(rust)
    assert py["status"] == "form_closure"


def test_load_options_are_the_commands_loading_flags(cli_json):
    obj = fcgrasp.load(FIXTURES / "airfoil.ply", resample=300, seed=5, com="points")
    assert len(obj) == 300
    py = obj.plan(friction=0.5, seed=5, objective="first")
    rust = cli_json(
        "plan", FIXTURES / "airfoil.ply", "--resample", 300, "--com", "points", "--friction", 0.5,
        "--seed", 5, "--objective", "first", "--json",
    )
    assert without_timing(py) == without_timing(rust)


def test_check_gives_the_commands_report(sphere, cli_json):
    py = sphere.check([0, 300, 500], friction=0.5)
    rust = cli_json("check", "builtin:sphere", "--grasp", "0,300,500", "--friction", 0.5, "--json")
    assert py == rust
    # A form-closure grasp (its certificate is the coefficients alpha), and frictionless
    # contacts (no friction in the quality), each against the command.
    grasp = sphere.plan(friction=0.5, seed=7, objective="first")["grasp"]
    py = sphere.check(grasp, friction=0.5, cone_sides=6)
    assert py["certificate"]["kind"] == "form_closure"
    rust = cli_json("check", "builtin:sphere", "--grasp", ",".join(map(str, grasp)), "--friction", 0.5,
                    "--cone-sides", 6, "--json")
    assert py == rust
    seven = ",".join(str(i) for i in range(0, 700, 100))
    assert sphere.check(list(range(0, 700, 100)), torque_scale=2.0) == cli_json(
        "check", "builtin:sphere", "--grasp", seven, "--torque-scale", 2, "--json")
    frictionless = sphere.check(list(range(0, 700, 100)))
    assert frictionless["form_closure"] is False and frictionless["rank"] < 6
    assert frictionless["quality"]["epsilon_l1"] == 0.0
    assert "quality" not in sphere.check([0, 300, 500], friction=0.5, quality=False)


def test_check_many_agrees_with_check(airfoil):
    rng = np.random.default_rng(11)
    grasps = np.array([rng.choice(len(airfoil), 4, replace=False) for _ in range(300)])
    many = airfoil.check_many(grasps, friction=0.5, cone_sides=6)
    assert set(many) == {"form_closure", "po", "pq", "rank", "epsilon_l1", "epsilon_linf", "min_singular_value", "isotropy"}
    assert 0 < many["form_closure"].sum() < len(grasps), "the sample should hold both kinds"
    for k, g in enumerate(grasps):
        one = airfoil.check(g.tolist(), friction=0.5, cone_sides=6)
        assert many["form_closure"][k] == one["form_closure"]
        assert many["po"][k] == one["po"]
        assert (np.isnan(many["pq"][k]) and one["pq"] is None) or many["pq"][k] == one["pq"]
        assert many["rank"][k] == one["rank"]
        assert many["epsilon_l1"][k] == one["quality"]["epsilon_l1"]
        assert many["epsilon_linf"][k] == one["quality"]["epsilon_linf"]
    lean = airfoil.check_many(grasps, friction=0.5, cone_sides=6, quality=False)
    assert set(lean) == {"form_closure", "po", "pq", "rank"}
    assert (lean["form_closure"] == many["form_closure"]).all()


def test_objects_from_arrays_plan_like_their_source(sphere):
    again = fcgrasp.Object(sphere.points, sphere.normals, neighbors="knn:4")
    assert np.array_equal(again.points, sphere.points)
    plan = again.plan(friction=0.5, seed=1, objective="first")
    assert plan["status"] == "form_closure"
    assert again.check(plan["grasp"], friction=0.5)["form_closure"]
    # A cloud without normals: estimated.
    cloud = fcgrasp.Object(sphere.points, normals="estimate")
    assert np.allclose(np.einsum("ij,ij->i", cloud.normals, sphere.normals), 1.0, atol=1e-2)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda s: s.plan(friction=-1), "friction coefficient must be finite and > 0"),
        (lambda s: s.plan(heuristic="best"), "invalid value 'best' for '--heuristic"),
        (lambda s: s.plan(cone_sides=8), "--friction"),
        (lambda s: s.plan(json=True), "not a plan setting"),
        (lambda s: s.plan(time_limit=float("inf")), "not a finite number"),
        (lambda s: s.plan(no_such_setting=1), "unexpected argument '--no-such-setting"),
        (lambda s: s.plan(hand="no-such-hand.toml"), "cannot load the hand"),
        (lambda s: s.check([0, 0, 1]), "point 0 is repeated"),
        (lambda s: s.check([-1, 2, 3]), "-1 is not a point index"),
        (lambda s: s.check([5, 10**6]), "out of range"),
        (lambda s: s.check([1, 2, 3], lp="simplex9"), "unknown LP backend"),
        (lambda s: s.check([1, 2, 3], torque_scale=-2.0), "expected auto or a positive number"),
        (lambda s: s.check_many(np.array([[0, 1, 2], [3, 3, 4]])), "grasp 1: grasp: point 3 is repeated"),
        (lambda s: s.check_many(np.zeros((2, 0), dtype=int)), "at least one point"),
        (lambda s: fcgrasp.Object(np.zeros((4, 2))), "expected an (N, 3) array"),
        (lambda s: fcgrasp.Object(np.zeros((4, 3)), np.zeros((3, 3))), "3 rows for 4 points"),
        (lambda s: fcgrasp.Object([[0, 0, 0], [1, 0, 0], [0, 1, 0]]), "normal"),
        (lambda s: fcgrasp.load(FIXTURES / "no-such-file.ply"), "no-such-file.ply"),
        (lambda s: fcgrasp.load("builtin:sphere"), "fcgrasp.builtin"),
        (lambda s: fcgrasp.load(FIXTURES / "sphere.ply", resample=-3), "--resample"),
        (lambda s: fcgrasp.builtin("cube"), 'unknown built-in object "cube"'),
    ],
)
def test_bad_input_raises_value_error_with_the_commands_message(sphere, call, message):
    with pytest.raises(ValueError) as e:
        call(sphere)
    assert message in str(e.value)


def test_bad_plan_settings_say_what_the_command_says(sphere, cli):
    code, _, err = cli("plan", "builtin:sphere", "--friction", "-1", check=False)
    assert code == 2
    with pytest.raises(ValueError) as e:
        sphere.plan(friction=-1)
    assert err.strip() == f"error: {e.value}"
