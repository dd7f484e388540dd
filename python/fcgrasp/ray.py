"""``python -m fcgrasp.ray MANIFEST.jsonl --out RESULTS.jsonl``: a batch on a Ray cluster.

Each entry of a ``fcgrasp batch`` manifest becomes one Ray task that plans it with the
batch's own code, so the results file holds the lines ``fcgrasp batch`` writes (the same
fields, and the same plans for the same seeds; only the timing fields differ). The driver
alone writes, one whole line per finished entry, to a results file it holds locked, so:

* a rerun resumes: entries already in RESULTS are skipped, as batch skips them (and a
  last line cut off by an interruption is removed first);
* a worker killed mid-task loses nothing: Ray runs the task again (``--max-retries``), and
  the entry's line is written once, when a run of it finishes;
* ``--shard K/N`` runs the entries batch's ``--shard K/N`` would.

Without ``--address`` Ray starts a local cluster for the run; ``--address HOST:PORT`` (or
``auto``) joins a running one. Every node needs fcgrasp installed (docs/scaling.md).
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Dict, List, Optional, Sequence, Tuple

from . import _fcgrasp
from ._tasks import plan_entry

#: Exit codes, as ``fcgrasp batch`` uses them.
EXIT_OK = 0
EXIT_FAILED = 1
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130


def _shard(text: str) -> Tuple[int, int]:
    try:
        k, n = (int(p) for p in text.split("/"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected K/N with 0 <= K < N, got {text!r}")
    if n <= 0 or not 0 <= k < n:
        raise argparse.ArgumentTypeError(f"expected K/N with 0 <= K < N, got {text!r}")
    return k, n


class _Progress:
    """One line on stderr: rewritten in place on a terminal, else every tenth of the run."""

    def __init__(self, total: int, quiet: bool) -> None:
        self.total = total
        self.quiet = quiet
        self.tty = sys.stderr.isatty()
        self.next_report = 0
        self.start = time.monotonic()

    def update(self, written: int, failed: int) -> None:
        if self.quiet or self.total == 0:
            return
        if not self.tty and written < self.next_report and written < self.total:
            return
        self.next_report = written + max(1, self.total // 10)
        rate = written / max(time.monotonic() - self.start, 1e-9)
        text = f"{written}/{self.total} entries ({failed} failed), {rate:.1f}/s"
        print(("\r" + text) if self.tty else text, end="" if self.tty else "\n", file=sys.stderr)

    def close(self) -> None:
        if self.tty and not self.quiet and self.total:
            print(file=sys.stderr)


def run(
    manifest: str,
    out: str,
    address: Optional[str] = None,
    shard: Optional[Tuple[int, int]] = None,
    max_retries: int = 3,
    max_in_flight: Optional[int] = None,
    quiet: bool = False,
) -> Dict[str, int]:
    """Runs the manifest's pending entries as Ray tasks; returns the counts (``planned``,
    ``failed``: entries written with an error line, ``lost``: entries whose task failed
    ``max_retries + 1`` times and were not written, ``done_before``, ``other_shards``).

    Raises ``ValueError`` for bad input (the batch's messages), before Ray starts."""
    import ray

    session = _fcgrasp.BatchSession(manifest, out, shard)
    stale = session.stale_message()
    if stale:
        print(stale, file=sys.stderr)
    todo: List[Tuple[int, str]] = session.todo()
    counts = {
        "planned": 0,
        "failed": 0,
        "lost": 0,
        "done_before": session.shard_entries - len(todo),
        "other_shards": session.entries - session.shard_entries,
    }
    if not todo:
        return counts
    started = not ray.is_initialized()
    if started:
        ray.init(address=address, include_dashboard=False, log_to_driver=False, configure_logging=False)
    try:
        task = ray.remote(num_cpus=1, max_retries=max_retries)(plan_entry)
        if max_in_flight is None:
            max_in_flight = max(4, 4 * int(ray.cluster_resources().get("CPU", 1)))
        progress = _Progress(len(todo), quiet)
        pending: Dict[object, int] = {}
        queue = iter(todo)
        exhausted = False
        while pending or not exhausted:
            while not exhausted and len(pending) < max_in_flight:
                item = next(queue, None)
                if item is None:
                    exhausted = True
                    break
                pending[task.remote(*item)] = item[0]
            if not pending:
                break
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                line = pending.pop(ref)
                try:
                    planned, text = ray.get(ref)
                except ray.exceptions.RayError as e:
                    counts["lost"] += 1
                    print(f"entry {line}: not planned: {type(e).__name__}: {e}", file=sys.stderr)
                    continue
                session.write(text)
                counts["planned" if planned else "failed"] += 1
                progress.update(counts["planned"] + counts["failed"], counts["failed"])
        progress.close()
    except KeyboardInterrupt:
        for ref in list(locals().get("pending", {})):
            ray.cancel(ref, force=True)
        raise
    finally:
        if started:
            ray.shutdown()
    return counts


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m fcgrasp.ray",
        description="Plan every entry of a fcgrasp batch manifest as Ray tasks, resumably.",
    )
    parser.add_argument("manifest", metavar="MANIFEST.jsonl")
    parser.add_argument("--out", required=True, metavar="RESULTS.jsonl")
    parser.add_argument("--address", default=None, help="a running cluster (HOST:PORT or auto); default: a local one")
    parser.add_argument("--shard", type=_shard, default=None, metavar="K/N")
    parser.add_argument("--max-retries", type=int, default=3, metavar="R", help="runs of a task after a worker dies (default 3)")
    parser.add_argument("--quiet", "-q", action="store_true", help="no progress or summary on stderr")
    a = parser.parse_args(argv)
    try:
        counts = run(a.manifest, a.out, a.address, a.shard, a.max_retries, quiet=a.quiet)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"interrupted: rerun the same command to resume ({a.out} holds whole lines)", file=sys.stderr)
        return EXIT_INTERRUPTED
    if not a.quiet:
        print(
            "{} entries: {} planned, {} failed, {} already done, {} in other shards".format(
                sum(counts[k] for k in ("planned", "failed", "lost", "done_before")) + counts["other_shards"],
                counts["planned"],
                counts["failed"],
                counts["done_before"],
                counts["other_shards"],
            ),
            file=sys.stderr,
        )
    if counts["lost"]:
        print(f"{counts['lost']} entries were not planned (their tasks kept failing); rerun to resume", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
