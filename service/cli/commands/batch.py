"""``antpath batch JOBS.jsonl``: many plans (one request per line) on the local pool or Dask."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from antpath.service.cli.commands.outputs import check_folder
from antpath.service.cli.commands.plan import add_scheduler_argument, whole_number

#: The exit code when every job was read but some failed (their problems are in the results).
JOBS_FAILED = 1


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``antpath batch`` subcommand and its options to ``sub``."""
    p = sub.add_parser("batch", help="run many plans, one request per line of a JSONL file, "
                                     "on local processes or a Dask cluster (resumable)")
    p.add_argument("jobs", help='JSONL file: one plan request per line, e.g. {"scene": '
                                '"cell.json", "points": [1, 50], "preset": "paper", '
                                '"seed": 1}; scene paths are relative to the file')
    p.add_argument("--out", default="antpath-batch",
                   help="output folder: results.jsonl, one line per job in input order "
                        "(default ./antpath-batch); a rerun skips the jobs already there")
    add_scheduler_argument(p, what="run")
    p.add_argument("--workers", type=whole_number(1, 1024), default=None, metavar="N",
                   help="local worker processes without --scheduler (default: one per CPU)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.epilog = (f"Exit code 0 when every job is done, {JOBS_FAILED} when a job failed (its "
                "problem is its line in results.jsonl; a rerun retries only the failed and "
                "missing jobs), 2 for a bad jobs file or option.")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run the jobs file's plans; the exit code (0, or :data:`JOBS_FAILED` when a job failed)."""
    from tqdm import tqdm

    from antpath.service.execution.batch import read_jobs, run_batch
    from antpath.service.execution.executor import open_executor
    from antpath.service.execution.progress import want_progress

    jobs_file = Path(args.jobs)
    out = check_folder(args.out, "--out")
    n = len(read_jobs(jobs_file))  # a bad line fails before a cluster is started
    executor = open_executor(args.scheduler) if args.scheduler else None
    t0 = time.perf_counter()
    try:
        with tqdm(total=n, desc="batch", unit="job", disable=not want_progress(args.quiet),
                  file=sys.stderr, dynamic_ncols=True) as bar:
            report = run_batch(jobs_file, out, executor=executor,
                               workers=args.workers, on_done=lambda _: bar.update(1))
    finally:
        if executor is not None:
            executor.close()
    print(f"{report.jobs} jobs: {report.done} done, {report.failed} failed, {report.skipped} "
          f"already in {report.results} ({time.perf_counter() - t0:.1f} s)")
    if report.failed:
        print(f"antpath batch: {report.failed} of {report.jobs} jobs failed; their problems "
              f"are in {report.results}", file=sys.stderr)
        return JOBS_FAILED
    return 0
