"""docs/python.md stays true: its pycon blocks run as doctests, its worked example as it
stands (on a stand-in mesh), and the package docstring's example too.

``python test_docs.py --render MESH.stl OUT.png`` runs the worked example on a real mesh
(the page's picture came from the YCB mustard bottle this way).
"""

import doctest
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PAGE = REPO / "docs" / "python.md"
EXAMPLE_MESH = "006_mustard_bottle.stl"


def _worked_example():
    text = PAGE.read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    example = [b for b in blocks if EXAMPLE_MESH in b and "savefig" in b]
    assert len(example) == 1, "docs/python.md should have one worked example"
    return example[0]


def _run_example(mesh: Path, workdir: Path) -> subprocess.CompletedProcess:
    shutil.copy(mesh, workdir / EXAMPLE_MESH)
    script = workdir / "example.py"
    script.write_text(_worked_example())
    return subprocess.run([sys.executable, str(script)], cwd=workdir, capture_output=True, text=True, timeout=600)


def test_the_pycon_examples_print_what_the_page_shows():
    cwd = os.getcwd()
    os.chdir(REPO)  # the page loads fixtures/ by relative path
    try:
        failures, tried = doctest.testfile(str(PAGE), module_relative=False, optionflags=doctest.ELLIPSIS)
    finally:
        os.chdir(cwd)
    assert tried > 10
    assert failures == 0


def test_the_package_docstring_example():
    import fcgrasp

    failures, tried = doctest.testmod(fcgrasp)
    assert tried > 0 and failures == 0


def test_the_worked_example_runs_as_it_stands(tmp_path):
    trimesh = __import__("pytest").importorskip("trimesh") if not os.environ.get("CI") else __import__("trimesh")
    if not os.environ.get("CI"):
        __import__("pytest").importorskip("matplotlib")
    # A bottle-sized capsule in metres stands in for the YCB mesh.
    stand_in = trimesh.creation.capsule(height=0.12, radius=0.03, count=[24, 24])
    stand_in.export(tmp_path / "stand-in.stl")
    p = _run_example(tmp_path / "stand-in.stl", tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("form_closure ["), p.stdout
    assert (tmp_path / "grasp.png").stat().st_size > 10_000


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--render":
        with tempfile.TemporaryDirectory() as d:
            p = _run_example(Path(sys.argv[2]).resolve(), Path(d))
            sys.stdout.write(p.stdout)
            sys.stderr.write(p.stderr)
            if p.returncode == 0:
                shutil.copy(Path(d) / "grasp.png", sys.argv[3])
            sys.exit(p.returncode)
    print(__doc__)
    sys.exit(2)
