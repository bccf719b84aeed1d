"""``antpath tsp FILE.tsp``: a symmetric TSPLIB instance as a closed tour.

Solved by the order solver of the auto mode (ant colony system with 2-opt + Or-opt), with
TSPLIB's integer distances.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

from antpath.service.errors import UserError


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``antpath tsp`` subcommand and its options to ``sub``."""
    p = sub.add_parser("tsp", help="solve a TSPLIB instance (closed tour) with the order solver")
    p.add_argument("file", help="TSPLIB .tsp file, TYPE TSP (symmetric; EUC_2D, CEIL_2D, ATT, "
                                "GEO, EXPLICIT, ...); ATSP is refused")
    p.add_argument("--seconds", type=float, default=10.0,
                   help="time limit of the colonies (default 10)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: name, dimension, tour, length, seconds")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Solve the TSPLIB instance and print the tour's length (or JSON); the exit code (0)."""
    if not (math.isfinite(args.seconds) and 0 < args.seconds <= 86400):
        raise UserError(f"must be in (0, 86400], got {args.seconds!r}", field="--seconds")
    if not 0 <= args.seed < 2**63:
        raise UserError(f"must be in [0, 2^63), got {args.seed!r}", field="--seed")
    import numpy as np

    from antpath.aco.order import OrderOptions, find_order, tsplib

    t0 = time.perf_counter()
    inst = tsplib.read(args.file)
    res = find_order(inst.matrix.astype(np.float64), rng=np.random.default_rng(args.seed),
                     closed=True,
                     options=OrderOptions(seconds=args.seconds, stall=10**9, colonies=10**9))
    tour = [int(v) for v in res.order[:-1]]
    length = tsplib.tour_length(inst.matrix, tour)
    doc = {"name": inst.name, "dimension": inst.dimension, "tour": [v + 1 for v in tour],
           "length": length, "seconds": time.perf_counter() - t0}
    if args.json:
        json.dump(doc, sys.stdout)
        sys.stdout.write("\n")
    else:
        print(f"{inst.name}: {inst.dimension} nodes ({inst.weight_type}), tour length {length} "
              f"({res.colonies} colonies, start tour {int(round(res.start_length))}, "
              f"stopped by {res.stop}, {doc['seconds']:.1f} s)")
    return 0
