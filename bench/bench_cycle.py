"""Cycle time with a robot (issue 25): toppra against an independent optimum, and its speed.

``python -m bench.bench_cycle`` plans the RS013N work cell example (the demo's targets, the
arm stage on), takes the arm's joint path (``service/execution/robot_timing.joint_path``)
and times it twice: toppra (``time_optimal``, the planner's) and the phase-plane
integration of ``bench/topp_reference.py`` (a different algorithm on the same spline path,
the same limits and stops). Reports both cycle times, their ratio, and toppra's wall
seconds (median of the runs; the anchor: the joint path's own sampling, same process).
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

from bench.common import Section, machine, table


def measure(runs: int = 3) -> dict[str, float]:
    import antpath
    from antpath.geometry.robot.kinematics import Kinematics
    from antpath.service.cli.commands.demo import RS013N_TARGETS
    from antpath.service.execution.robot_timing import joint_path, time_optimal
    from bench.topp_reference import cycle_time

    planner = antpath.Planner(antpath.example("rs013n"))
    doc = dict(planner.plan(list(RS013N_TARGETS), mode="manual", seed=5).to_doc())
    spec = planner.scene.robot
    model = spec.robot_model
    kin = Kinematics(model, tcp=spec.tcp)
    flags = [(c["shoulder"], c["elbow"], c["wrist"]) for c in doc["configuration"]]
    stops = np.zeros(len(doc["waypoints"]), bool)
    stops[doc["timing"]["stops"]] = True
    path_s, topp_s = [], []
    for _ in range(runs):
        t0 = time.perf_counter()
        path = joint_path(kin, np.asarray(doc["joints"]), flags, doc["motions"])
        t1 = time.perf_counter()
        timed = time_optimal(path, stops, velocity=model.velocity,
                             acceleration=model.acceleration, tcp_speed=spec.tcp_speed)
        t2 = time.perf_counter()
        path_s.append(t1 - t0)
        topp_s.append(t2 - t1)
    ref = cycle_time(path.s, path.q, path.vertex[doc["timing"]["stops"]],
                     velocity=model.velocity, acceleration=model.acceleration,
                     tcp_speed=spec.tcp_speed)
    return {"vertices": len(doc["waypoints"]), "stops": len(doc["timing"]["stops"]),
            "samples": len(path.s), "toppra": timed.timing.cycle_time_s, "reference": ref,
            "toppra_s": statistics.median(topp_s), "path_s": statistics.median(path_s)}


def run(*, quick: bool = False, runs: int = 3) -> Section:
    """The ``cycle`` section."""
    m = measure(1 if quick else max(runs, 3))
    sec = Section("cycle", "Cycle time with a robot: toppra (issue 25)")
    ratio = m["toppra"] / m["reference"]
    sec.add("RS013N work cell example, the demo's targets, manual, seed 5: the arm's joint "
            f"path ({m['vertices']} vertices, {m['stops']} stops, {m['samples']} samples). "
            "toppra is the planner's parametrization; the reference is the phase-plane "
            "integration of `bench/topp_reference.py` on the same cubic-spline path and "
            "limits (KHI's joint_limits.yaml).\n\n"
            + table(["toppra cycle s", "reference cycle s", "ratio", "toppra s (median)",
                     "path sampling s (anchor)"],
                    [[f"{m['toppra']:.3f}", f"{m['reference']:.3f}", f"{ratio:.4f}",
                      f"{m['toppra_s']:.3f}", f"{m['path_s']:.3f}"]]))
    sec.target("cycle time within 5 % of an independent optimum of the same path",
               abs(ratio - 1) <= 0.05, f"ratio {ratio:.4f}")
    sec.target("the parametrization <= 1 s", m["toppra_s"] <= 1.0, f"{m['toppra_s']:.3f} s")
    o = objectives()
    (tl, ll, sl), (tt, lt, st) = o["length"], o["time"]  # type: ignore[misc]
    sec.add("Order by time (`--objective time`): 20 random free targets of the RS013N cell "
            "that the arm serves (seed 25; a target the plan refuses is replaced), auto "
            "mode, seed 5, each objective's plan with the arm stage and toppra's cycle time."
            "\n\n" + table(["objective", "cycle s", "length m", "plan s (wall)"],
                            [["length", f"{tl:.3f}", f"{ll:.4f}", f"{sl:.1f}"],
                             ["time", f"{tt:.3f}", f"{lt:.4f}", f"{st:.1f}"]]))
    sec.target("RS013N, 20 targets: objective time never slower than length", tt <= tl,
               f"{tt:.3f} s vs {tl:.3f} s ({100 * (tt / tl - 1):+.1f} %)")
    return sec


def main() -> None:
    print(machine(), file=sys.stderr)
    print(run().markdown())


if __name__ == "__main__":
    main()


def objectives(k: int = 20, seed: int = 25) -> dict[str, object]:
    """Both objectives' cycle times on ``k`` random reachable free targets of the cell."""
    import antpath
    from antpath.geometry.errors import AntpathError
    from antpath.geometry.robot.kinematics import Kinematics

    planner = antpath.Planner(antpath.example("rs013n"))
    spec = planner.scene.robot
    kin = Kinematics(spec.robot_model, tcp=spec.tcp)
    grid = planner.grid
    rng = np.random.default_rng(seed)
    pts = np.asarray(grid.points)[np.asarray(grid.obs) == 1]
    poses = np.repeat(np.eye(4)[None], len(pts), axis=0)
    poses[:, :3, :3] = spec.tool_rotation
    poses[:, :3, 3] = pts
    ok = kin.inverse(np.linalg.inv(spec.base)[None] @ poses).valid.any(axis=1)
    pool = pts[ok & (pts[:, 2] > 0.1)]
    chosen = list(rng.choice(len(pool), size=k, replace=False))
    out: dict[str, object] = {}
    for _ in range(40):  # a target the arm cannot serve is replaced (the plan names it)
        targets = [tuple(float(c) for c in pool[i]) for i in chosen]
        try:
            for objective in ("length", "time"):
                t0 = time.perf_counter()
                doc = planner.plan(targets, mode="auto", seed=5, objective=objective).to_doc()
                out[objective] = (float(doc["timing"]["cycle_time_s"]), float(doc["length"]),
                                  time.perf_counter() - t0)
            return out
        except AntpathError as exc:
            field = str(exc.field or "")
            if not field.startswith("waypoints["):
                raise
            bad = int(field.split("[")[1].split("]")[0])
            fresh = [i for i in range(len(pool)) if i not in chosen]
            chosen[bad] = int(rng.choice(fresh))
    raise RuntimeError("no 20 targets the arm serves")
