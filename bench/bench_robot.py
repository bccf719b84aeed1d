"""The arm (geometry/robot): cost per configuration of FK, IK and the link check; libraries.

What it measures, on the built-in RS013N (``python -m bench --only robot``):

* URDF parsing: yourdfpy (what antpath uses) against Pinocchio's ``buildModelFromXML``;
* forward kinematics per configuration: antpath's vectorised numpy code against
  Pinocchio (``forwardKinematics`` per configuration, C++ in a Python loop) and yourdfpy's
  scene graph (``update_cfg`` + ``get_transform``); agreement of the three;
* inverse kinematics per pose (all 8 branches, closed form, a numba kernel) and the numeric
  fallback (an RS007N with joint 6 moved off the wrist centre);
* the conservative link screening per configuration (sphere sets against the workcell's
  original meshes) and python-fcl's exact clearances per configuration;
* the planner's question: for a batch of grid cells times 8 spins about the tool axis,
  which IK branches are valid and clear (IK + screening of every valid branch), per pose;
* motion certificates (the Schwarzer-Saha-Latombe bisection) of a joint and a linear move.
"""

from __future__ import annotations

import io
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from bench.common import Section, median, table

ROOT = Path(__file__).resolve().parents[1]


def _best(fn: Any, runs: int) -> float:
    """Median wall seconds of ``fn()`` over ``runs`` runs."""
    ts = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return median(ts)


def _scene(model_name: str = "khi-rs013n") -> tuple[Any, Any, np.ndarray]:
    """The workcell example's obstacles and the arm placed before the cart."""
    from antpath.geometry.collision import World
    from antpath.geometry.robot.kinematics import pose_matrix
    from antpath.service.storage.scenefile import load_scene_file

    scene = load_scene_file(ROOT / "service" / "examples" / "workcell.json")
    base = pose_matrix(np.array([0.0, -1.05, 0.0]), np.zeros(3))
    return scene, World(scene), base


def run_plan(*, quick: bool = False, runs: int = 3) -> Section:
    """The RS013N workcell example planned with the arm (issue 24's targets).

    First plan: a fresh scene, grid, collision world and arm (the arm's cache cleared),
    then the plan (8 targets, manual, then auto); second plan: the same scene again.
    Anchor: the same plans without the ``robot`` entry (the tool alone), same process.
    """
    import json

    from antpath.geometry.collision import World
    from antpath.geometry.grid import build_grid
    from antpath.geometry.scene import parse_scene
    from antpath.request import PlanRequest
    from antpath.service.cli.commands.demo import RS013N_TARGETS
    from antpath.service.execution import arm as arm_stage
    from antpath.service.execution.planning import plan_report
    from antpath.service.storage.robots import file_robot_loader
    from antpath.service.storage.scenefile import file_mesh_loader

    path = ROOT / "service" / "examples" / "rs013n.json"
    doc = json.loads(path.read_text())
    alone = {k: v for k, v in doc.items() if k != "robot"}
    runs = 1 if quick else max(1, min(runs, 3))

    def load(d: dict[str, Any]) -> Any:
        return parse_scene(d, load_mesh=file_mesh_loader(path.parent),
                           load_robot=file_robot_loader(path.parent))

    rows, figures = [], {}
    for mode in ("manual", "auto"):
        req = PlanRequest(waypoints=RS013N_TARGETS, mode=mode, preset="default", seed=5)
        first, second, anchor = [], [], []
        report = None
        for _ in range(runs):
            arm_stage.clear_arms()  # a cold arm for the first plan
            t = time.perf_counter()
            scene = load(doc)
            world = World(scene)
            grid = build_grid(scene, world=world)
            report = plan_report(scene, grid, req, world=world)
            first.append(time.perf_counter() - t)
            t = time.perf_counter()
            report = plan_report(scene, grid, req, world=world)
            second.append(time.perf_counter() - t)
            t = time.perf_counter()
            s0 = load(alone)
            w0 = World(s0)
            plan_report(s0, build_grid(s0, world=w0), req, world=w0)
            anchor.append(time.perf_counter() - t)
        assert report is not None and report.arm is not None
        checks = report.robot_checks or {}
        f1, f2, fa = median(first), median(second), median(anchor)
        figures[mode] = (f1, f2)
        rows.append([mode, f"{f1:.2f} s", f"{f2:.2f} s", f"{fa:.2f} s", f"{f1 / fa:.2f}x",
                     str(len(report.waypoints)), f"{checks.get('seconds', 0.0):.2f} s",
                     str(checks.get("samples", 0)), str(checks.get("replanned_legs", [])),
                     f"{report.arm.min_link_clearance * 1000:.2f} mm",
                     ", ".join(sorted(set(report.arm.motions)))])
    # every free cell's robot movement point status (what `antpath grid --json` reports)
    scene = load(doc)
    world = World(scene)
    grid = build_grid(scene, world=world)
    t = time.perf_counter()
    counts = arm_stage.point_counts(arm_stage.arm_for(scene, world), grid)
    t_points = time.perf_counter() - t
    free = sum(counts.values())
    sec = Section("robot_plan", "The arm planned: the RS013N workcell example (issue 24)")
    sec.add("Scene `service/examples/rs013n.json` (the RS013N placed before the cart, a tool "
            "shaft as `tool_mesh`, spin free; 40 x 40 x 28 cells of 25 mm), the 8 targets of "
            "`antpath demo` (`RS013N_TARGETS`), seed 5, preset default. `first plan`: "
            "scene, grid, collision world, the arm (sphere cover, distance grids) and the "
            "plan, from nothing; `second plan`: the same request again on the same scene "
            "(the arm cached). Anchor: the first plan of the same scene without its `robot` "
            f"entry (the tool alone), same process. Medians of {runs} runs.\n\n" + table(
                ["mode", "first plan", "second plan", "anchor (tool alone)", "ratio",
                 "vertices", "arm stage", "samples", "replanned legs", "min link clearance",
                 "motions"], rows))
    sec.add(f"Every free cell's robot movement point status (`antpath grid --json` with a "
            f"robot; not part of a plan, which evaluates cells only in bands around a leg "
            f"the arm cannot follow): {free:,} cells in {t_points:.1f} s "
            f"({t_points / max(free, 1) * 1e6:.0f} us a cell, 12 spins x 8 branches): "
            + ", ".join(f"{k} {v:,}" for k, v in counts.items()) + ".")
    worst1 = max(f[0] for f in figures.values())
    worst2 = max(f[1] for f in figures.values())
    sec.target("RS013N workcell plan with the robot <= 30 s (first plan, from nothing)",
               worst1 <= 30.0, f"{worst1:.1f} s")
    sec.target("... and with every free cell's robot movement point evaluated too <= 30 s",
               worst1 + t_points <= 30.0, f"{worst1 + t_points:.1f} s")
    sec.target("a second plan on the same scene <= 5 s", worst2 <= 5.0, f"{worst2:.2f} s")
    return sec


def run(*, quick: bool = False, runs: int = 5, part: str = "kinematics") -> Section:
    if part == "plan":
        return run_plan(quick=quick, runs=runs)
    import pinocchio as pin
    import yourdfpy

    from antpath.geometry.robot.collision import ArmCollider
    from antpath.geometry.robot.kinematics import Kinematics, invert_pose, pose_matrix
    from antpath.geometry.robot.model import build_model
    from antpath.geometry.robot.motion import (
        MotionBound,
        certify_joint_motion,
        certify_linear_motion,
    )
    from antpath.service.storage import robots as robotlib

    sec = Section("robot", "The arm: kinematics and link checks (geometry/robot)")
    runs = max(2, min(runs, 5))
    n = 2000 if quick else 20000
    name = "khi-rs013n"
    folder, urdf_name = robotlib.BUILTIN[name]
    from importlib import resources

    root = resources.files("antpath.service.robots").joinpath(folder)
    text = root.joinpath(urdf_name).read_text(encoding="utf-8")
    files = robotlib._folder_files(root)

    # ---------------------------------------------------------------- parsing
    t_yd = _best(lambda: yourdfpy.URDF.load(io.BytesIO(text.encode()), build_scene_graph=False,
                                            load_meshes=False), runs)
    t_pin = _best(lambda: pin.buildModelFromXML(text), runs)
    t_model = _best(lambda: build_model(text, files), max(1, runs // 2))
    model = robotlib.builtin_model(name)
    tcp = pose_matrix(np.array([0.0, 0.0, 0.15]), np.zeros(3))
    kin = Kinematics(model, tcp=tcp)

    # ---------------------------------------------------------------- FK
    rng = np.random.default_rng(0)
    q = rng.uniform(model.lower, model.upper, (n, 6))
    kin.forward(q[:10])
    t_fk = _best(lambda: kin.forward(q), runs) / n
    pm = pin.buildModelFromXML(text)
    pd = pm.createData()
    fid = pm.getFrameId("link6")
    m_pin = min(n, 5000)

    def pin_fk() -> np.ndarray:
        out = np.empty((m_pin, 3))
        for i in range(m_pin):
            pin.framesForwardKinematics(pm, pd, q[i])
            out[i] = pd.oMf[fid].translation
        return out

    t_pin_fk = _best(pin_fk, runs) / m_pin
    yd = yourdfpy.URDF.load(io.BytesIO(text.encode()), build_scene_graph=True,
                            load_meshes=False)
    m_yd = 200

    def yd_fk() -> np.ndarray:
        out = np.empty((m_yd, 3))
        for i in range(m_yd):
            yd.update_cfg(dict(zip(model.joint_names, q[i], strict=True)))
            out[i] = yd.get_transform("link6")[:3, 3]
        return out

    t_yd_fk = _best(yd_fk, max(1, runs // 2)) / m_yd
    ours = kin.forward(q[:m_pin])[:, -1, :3, 3]
    gap_pin = float(np.abs(ours - pin_fk()).max())
    gap_yd = float(np.abs(ours[:m_yd] - yd_fk()).max())
    sec.add("Robot: KHI RS013N (built-in, 7 bodies, 68,858 collision triangles). "
            f"Timings are medians of {runs} runs; per-configuration costs divide a batch's "
            "time by its size.")
    sec.add("### URDF parsing and forward kinematics\n\n" + table(
        ["what", "antpath (yourdfpy + numpy)", "Pinocchio 4.1", "yourdfpy scene graph"],
        [["parse the URDF (no meshes)", f"{t_yd * 1e3:.2f} ms", f"{t_pin * 1e3:.2f} ms", "-"],
         ["whole model with meshes (antpath)", f"{t_model:.2f} s", "-", "-"],
         ["FK per configuration (all 7 bodies; Pinocchio: all frames)",
          f"{t_fk * 1e6:.2f} us (batch of {n})", f"{t_pin_fk * 1e6:.2f} us (Python loop)",
          f"{t_yd_fk * 1e6:.0f} us"],
         ["largest flange position difference to antpath", "-", f"{gap_pin:.1e} m",
          f"{gap_yd:.1e} m"]]))
    sec.add("Choice: yourdfpy parses the URDF (a 220 kB pure-Python package; Pinocchio "
            "installs about 380 MB of compiled libraries) and antpath's own numpy forward "
            "kinematics runs vectorised over the batch, as fast per configuration as "
            "Pinocchio's C++ called from a Python loop (and it gives every body's pose, "
            "which the link check needs). Parsing is done once per model: Pinocchio's "
            "faster parse does not matter next to reading the meshes.")

    # ---------------------------------------------------------------- IK
    poses = kin.tcp_pose(q)
    kin.inverse(poses[:10])
    t_ik = _best(lambda: kin.inverse(poses, reference=q), runs) / n
    sol = kin.inverse(poses, reference=q)
    back = kin.tcp_pose(np.nan_to_num(sol.q.reshape(-1, 6))).reshape(n, 8, 4, 4)
    exists = ~np.isnan(sol.q[..., 0])
    ik_err = float(np.abs(back - poses[:, None]).max(axis=(2, 3))[exists].max())
    old = '<origin rpy="0 1.5707963267948966 0" xyz="0.078 0 0" />'
    folder7, urdf7 = robotlib.BUILTIN["khi-rs007n"]
    root7 = resources.files("antpath.service.robots").joinpath(folder7)
    text7 = root7.joinpath(urdf7).read_text(encoding="utf-8").replace(
        old, '<origin rpy="0 1.5707963267948966 0" xyz="0.078 0.06 0" />')
    kin_num = Kinematics(build_model(text7, robotlib._folder_files(root7)))
    qn = rng.uniform(kin_num.model.lower * 0.8, kin_num.model.upper * 0.8, (20, 6))
    pn = kin_num.tcp_pose(qn)
    t_num = _best(lambda: kin_num.inverse(pn, reference=qn), 1) / len(qn)
    sn = kin_num.inverse(pn, reference=qn)
    found = float(np.mean(np.nanmin(np.abs(sn.q - qn[:, None]).max(axis=2), axis=1) < 1e-6))
    sec.add("### Inverse kinematics\n\n" + table(
        ["solver", "per pose", "branches", "largest FK(IK(pose)) - pose"],
        [[f"closed form, one numba kernel (RS013N, batch of {n})", f"{t_ik * 1e6:.2f} us",
          f"{exists.sum() / n:.2f} per pose", f"{ik_err:.1e}"],
         ["numeric fallback (RS007N, joint 6 off the wrist; 32 seeds, damped least squares)",
          f"{t_num * 1e3:.1f} ms", f"{(~np.isnan(sn.q[..., 0])).sum() / len(qn):.2f} per pose"
          f" (source configuration found: {found:.0%})", "-"]]))

    # ---------------------------------------------------------------- link check
    scene, world, base = _scene(name)
    t = time.perf_counter()
    col = ArmCollider(kin, world, base=base, check_base=False)
    t_col = time.perf_counter() - t
    qc = q.copy()
    col.screen(qc[:10])
    t_scr = _best(lambda: col.screen(qc), runs) / n
    scr = col.screen(qc)
    m_ex = 10 if quick else 40
    col.clearances(qc[:1])
    t_ex = _best(lambda: col.clearances(qc[:m_ex]), 1) / m_ex
    ex = col.clearances(qc[:m_ex]).min(axis=1)
    admits_bad = int(np.sum(scr.clear[:m_ex] & (ex <= 0)))
    n_sph = len(col._c_rad)
    n_fine = len(col._f_rad)
    sec.add("### Link collision check (workcell example: the cart and a base mesh, "
            f"{sum(len(m.tris) for m in world._meshes):,} triangles; the RS013N base at "
            "(0, -1.05, 0))\n\n" + table(
                ["check", "per configuration", "note"],
                [["conservative screening (sphere sets, 2 levels)",
                  f"{t_scr * 1e6:.1f} us (batch of {n})",
                  f"{n_sph} coarse / {n_fine} fine spheres; {scr.clear.mean():.0%} of random "
                  f"configurations clear; set-up {t_col:.1f} s"],
                 ["exact clearances (python-fcl, every body)", f"{t_ex * 1e3:.1f} ms",
                  f"{m_ex} configurations; screening admitted {admits_bad} that FCL refuses"]]))
    sec.target("screening never admits what the exact check refuses", admits_bad == 0,
               f"{admits_bad} of {m_ex}")

    # ---------------------------------------------------------------- the planner's batch
    lo, hi = scene.workspace_min, scene.workspace_max
    k = 6 if quick else 12
    g = np.stack(np.meshgrid(*[np.linspace(lo[i], hi[i], k) for i in range(3)],
                             indexing="ij"), axis=-1).reshape(-1, 3)
    spins = np.radians(np.arange(8) * 45.0)
    cells = np.repeat(g, len(spins), axis=0)
    spin = np.tile(spins, len(g))
    down = pose_matrix(np.zeros(3), np.array([180.0, 0.0, 0.0]))[:3, :3]
    cs, sn_ = np.cos(spin), np.sin(spin)
    rz = np.zeros((len(spin), 3, 3))
    rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1], rz[:, 2, 2] = cs, -sn_, sn_, cs, 1.0
    scene_poses = np.zeros((len(cells), 4, 4))
    scene_poses[:, :3, :3] = down @ rz
    scene_poses[:, :3, 3] = cells
    scene_poses[:, 3, 3] = 1.0
    base_poses = invert_pose(base) @ scene_poses   # for the motion certificates below

    def batch() -> np.ndarray:
        return col.branches(scene_poses)[1]

    batch()
    t_batch = _best(batch, runs)
    ok = batch()
    served = float(ok.any(axis=1).mean())
    per_pose = t_batch / len(base_poses)
    sec.add("### The planner's question: which branches are valid and clear\n\n"
            f"{len(g)} grid cells of the workcell's workspace x 8 spins about the tool axis "
            f"(tool pointing down, TCP 0.15 m beyond the flange) = {len(base_poses)} poses: "
            "IK of every pose (8 branches), then the screening of every branch that is "
            "within the limits and away from singularities.\n\n" + table(
                ["poses", "total", "per pose", "valid branches", "valid and clear",
                 "poses served"],
                [[len(base_poses), f"{t_batch * 1e3:.0f} ms", f"{per_pose * 1e6:.1f} us",
                  int(kin.inverse(base_poses).valid.sum()), int(ok.sum()),
                  f"{served:.0%}"]]))
    sec.target("robot movement point (IK of 8 branches + link screening) <= 100 us per pose",
               per_pose <= 100e-6, f"{per_pose * 1e6:.1f} us")
    sec.target("forward kinematics <= 10 us per configuration", t_fk <= 10e-6,
               f"{t_fk * 1e6:.2f} us")
    sec.target("closed-form IK (8 branches) <= 50 us per pose", t_ik <= 50e-6,
               f"{t_ik * 1e6:.2f} us")

    # ---------------------------------------------------------------- motion certificates
    bound = MotionBound.from_model(model)
    good = np.flatnonzero(ok.any(axis=1))
    cert_rows = []
    if len(good) >= 2:
        i0, i1 = good[0], good[len(good) // 2]
        b0 = int(np.flatnonzero(ok[i0])[0])
        s0 = kin.inverse(base_poses[[i0, i1]])
        q0 = s0.q[0, b0]
        same = np.flatnonzero(ok[i1])
        q1 = s0.q[1, same[0]]
        t = time.perf_counter()
        cj = certify_joint_motion(q0, q1, col.clearances, bound)
        tj = time.perf_counter() - t
        cert_rows.append(["joint move between two served cells", cj.certified,
                          f"{cj.min_clearance:.4f} m", cj.samples, f"{tj:.2f} s"])
        p1 = base_poses[i0].copy()
        p1[:3, 3] += [0.1, 0.1, 0.0]
        t = time.perf_counter()
        cl, qs = certify_linear_motion(kin, q0, base_poses[i0], p1, col.clearances, bound)
        tl = time.perf_counter() - t
        cert_rows.append(["linear move of 0.14 m from a served cell", cl.certified or cl.reason,
                          f"{cl.min_clearance:.4f} m", cl.samples, f"{tl:.2f} s"])
    sec.add("### Motion certificates (bisection with the Schwarzer-Saha-Latombe bound, exact "
            "clearances by python-fcl)\n\n" + table(
                ["motion", "certified", "certified min clearance", "samples", "time"],
                cert_rows))
    sec.add(f"numpy {np.__version__}, Pinocchio {pin.__version__}, Python "
            f"{sys.version.split()[0]}.")
    return sec


if __name__ == "__main__":
    print(run(quick="--quick" in sys.argv).markdown())
