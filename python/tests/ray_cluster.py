"""Run inside a fresh network namespace by test_ray.py (``unshare --net``): brings up
loopback, starts a two-CPU Ray head on 127.0.0.1, runs the Ray runner against it with
``--address`` while killing one worker in the middle of a task, runs it again (which must
find everything done), and stops the cluster.

Usage: python ray_cluster.py MANIFEST RESULTS WORKDIR
"""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

manifest, results, work = sys.argv[1], sys.argv[2], Path(sys.argv[3])
bindir = Path(sys.executable).parent
env = dict(os.environ, RAY_AUTH_MODE="disabled", RAY_USAGE_STATS_ENABLED="0")


def sh(*args, **kw):
    return subprocess.run(list(args), env=env, check=True, **kw)


def kill_one_worker(stop, killed_file):
    """SIGKILLs the first Ray worker seen running a plan_entry task."""
    while not stop.is_set():
        ps = subprocess.run(["ps", "-eo", "pid=,args="], capture_output=True, text=True).stdout
        for row in ps.splitlines():
            pid, _, args = row.strip().partition(" ")
            if args.startswith("ray::plan_entry"):
                os.kill(int(pid), signal.SIGKILL)
                killed_file.write_text(pid)
                return
        time.sleep(0.01)


sh("ip", "link", "set", "lo", "up")
sh(
    str(bindir / "ray"), "start", "--head", "--node-ip-address", "127.0.0.1", "--port", "6379",
    "--num-cpus", "2", "--include-dashboard=false", "--disable-usage-stats",
    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
)
try:
    runner = [sys.executable, "-m", "fcgrasp.ray", manifest, "--out", results, "--address", "127.0.0.1:6379"]
    stop = threading.Event()
    killer = threading.Thread(target=kill_one_worker, args=(stop, work / "killed"))
    killer.start()
    first = subprocess.run(runner, env=env, capture_output=True, text=True)
    stop.set()
    killer.join()
    (work / "first.err").write_text(first.stderr)
    (work / "first.rc").write_text(str(first.returncode))
    again = subprocess.run(runner, env=env, capture_output=True, text=True)
    (work / "again.err").write_text(again.stderr)
    (work / "again.rc").write_text(str(again.returncode))
finally:
    subprocess.run([str(bindir / "ray"), "stop", "--force"], env=env, capture_output=True)
