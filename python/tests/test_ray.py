"""The Ray runner against a real local Ray cluster, on loopback only.

The cluster runs inside a network namespace the test makes (``unshare --net`` with ``lo``
up), because Ray replaces 127.0.0.1 by the machine's interface address when it resolves
a cluster address; in a namespace with only loopback it keeps 127.0.0.1 everywhere. Token
authentication is off for this throwaway cluster (``RAY_AUTH_MODE=disabled``).
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import FIXTURES, without_timing

ON_CI = bool(os.environ.get("CI"))

if ON_CI:
    import ray  # noqa: F401  (CI installs it: a missing Ray is a failure there)
else:
    pytest.importorskip("ray")


def _can_unshare():
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        return False
    return subprocess.run(["unshare", "--net", "true"], capture_output=True).returncode == 0


needs_netns = pytest.mark.skipif(
    not ON_CI and not _can_unshare(), reason="needs root for unshare --net (and iproute2)"
)


def _manifest(path: Path):
    entries = []
    # Slow, deterministic entries (every restart runs: no time limit), so that a worker is
    # caught in the middle of one.
    for seed in range(6):
        entries.append({"object": "builtin:airfoil", "friction": 0.5, "fingers": 4, "seed": seed,
                        "improve_restarts": 40, "time_limit": 0, "no_trace": True})
    for seed in range(6):
        entries.append({"object": str(FIXTURES / "bulb.ply"), "friction": 0.3, "cone_sides": 20,
                        "seed": seed, "no_trace": True})
    entries.append({"object": str(FIXTURES / "no-such-file.ply")})
    lines = [json.dumps(e) for e in entries] + ["not json", "# a comment", ""]
    path.write_text("\n".join(lines) + "\n")
    return len(entries) + 1


def _results(path: Path):
    rows = [json.loads(l) for l in path.read_text().splitlines() if l.strip()]
    return rows, {r["entry"]: without_timing(r) for r in rows}


@needs_netns
def test_ray_runner_on_a_local_cluster_writes_the_batch_results_once_despite_a_killed_worker(tmp_path, cli):
    manifest = tmp_path / "manifest.jsonl"
    n = _manifest(manifest)
    batch_out, ray_out = tmp_path / "batch.jsonl", tmp_path / "ray.jsonl"
    cli("batch", manifest, "--out", batch_out, "--quiet")
    helper = Path(__file__).with_name("ray_cluster.py")
    p = subprocess.run(
        ["unshare", "--net", sys.executable, str(helper), str(manifest), str(ray_out), str(tmp_path)],
        capture_output=True, text=True, timeout=600,
    )
    assert p.returncode == 0, p.stderr
    first_err = (tmp_path / "first.err").read_text()
    assert (tmp_path / "first.rc").read_text() == "0", first_err
    assert (tmp_path / "killed").exists(), "no worker was caught running a task"
    assert f"{n} entries: {n - 2} planned, 2 failed, 0 already done" in first_err, first_err
    # Rerun: everything is done, nothing is written.
    assert (tmp_path / "again.rc").read_text() == "0"
    assert f"0 planned, 0 failed, {n} already done" in (tmp_path / "again.err").read_text()

    rows, by_entry = _results(ray_out)
    assert len(rows) == n, "an entry is missing or written twice"
    _, expected = _results(batch_out)
    assert by_entry == expected


@needs_netns
def test_ray_runner_shards_as_batch_does(tmp_path, cli):
    manifest = tmp_path / "manifest.jsonl"
    lines = [json.dumps({"object": "builtin:sphere", "friction": 0.5, "seed": s, "objective": "first"}) for s in range(5)]
    manifest.write_text("\n".join(lines) + "\n")
    cli("batch", manifest, "--out", tmp_path / "batch.jsonl", "--shard", "1/2", "--quiet")
    # A local cluster that ray.init starts (no --address), inside a namespace as well.
    p = subprocess.run(
        ["unshare", "--net", "sh", "-c",
         f"ip link set lo up && {sys.executable} -m fcgrasp.ray {manifest} --out {tmp_path / 'ray.jsonl'} --shard 1/2"],
        capture_output=True, text=True, timeout=600, env=dict(os.environ, RAY_AUTH_MODE="disabled"),
    )
    assert p.returncode == 0, p.stderr
    assert "5 entries: 2 planned, 0 failed, 0 already done, 3 in other shards" in p.stderr
    _, ray_rows = _results(tmp_path / "ray.jsonl")
    _, batch_rows = _results(tmp_path / "batch.jsonl")
    assert sorted(ray_rows) == [2, 4]
    assert ray_rows == batch_rows


def test_ray_runner_refuses_bad_input_before_starting_ray(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "fcgrasp.ray", str(tmp_path / "missing.jsonl"), "--out", str(tmp_path / "r.jsonl")],
        capture_output=True, text=True, timeout=120,
    )
    assert p.returncode == 2
    assert "cannot read the manifest" in p.stderr
    p = subprocess.run(
        [sys.executable, "-m", "fcgrasp.ray", "m.jsonl", "--out", "r.jsonl", "--shard", "3/2"],
        capture_output=True, text=True, timeout=120,
    )
    assert p.returncode == 2 and "K/N" in p.stderr
