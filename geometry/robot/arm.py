"""The arm of a scene along a tool path: robot movement points, the ladder, the certificate.

:class:`Arm` binds a scene's :class:`~antpath.geometry.robot.spec.RobotSpec` to its collision
:class:`~antpath.geometry.collision.World`: the kinematics with the scene's TCP, the link
screening (:class:`~antpath.geometry.robot.collision.ArmCollider`, the ``tool_mesh`` riding
on the flange) and the motion bound. It answers three questions, all in the scene frame:

* :meth:`Arm.point_status`: is a tool position a movement point for the robot? Some IK
  branch of some allowed orientation (spin samples about the tool's z, tilts up to
  ``tilt_deg``) lies within the joint limits, away from singularities by the kinematics'
  thresholds and has every link screened clear. Reason codes :data:`POINT_REASONS`.
* :meth:`Arm.follow`: one configuration per vertex of a tool path, chosen by a ladder
  search (Descartes' ladder graph): rungs are the valid, clear (branch, orientation) nodes
  of each vertex, an edge of a linear move keeps the branch and turns the tool by at most
  :data:`MAX_TURN_DEG`; the search minimises the joints' motion. Edges whose certificate
  fails are removed and the search runs again; where no linear edge is left a joint move
  (joint interpolation) may change the branch, certified with the tool's own shape.
* the certificate of every motion (:func:`~antpath.geometry.robot.motion.
  certify_linear_motion`, :func:`~antpath.geometry.robot.motion.certify_joint_motion`):
  every link's (and the tool mesh's) whole motion keeps more than the margin, the
  configurations the controller passes through stay within the limits, on one branch and
  away from singularities.

Pure: no I/O. Units: metres, radians (degrees for ``spin_deg``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
import trimesh
from numpy.typing import NDArray

from antpath.geometry.collision.world import World
from antpath.geometry.errors import RobotError
from antpath.geometry.robot.collision import ArmCollider
from antpath.geometry.robot.kinematics import (
    JOINT_LIMIT,
    OK,
    SINGULAR,
    UNREACHABLE,
    Kinematics,
    invert_pose,
)
from antpath.geometry.robot.motion import (
    MotionBound,
    MotionCertificate,
    certify_joint_motion,
    certify_linear_motion,
    certify_path,
)
from antpath.geometry.robot.spec import RobotSpec

__all__ = ["ARM_COLLISION", "Arm", "ArmFailure", "ArmPath", "MAX_TURN_DEG", "POINT_REASONS",
           "SPIN_STEP_DEG"]

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
B = NDArray[np.bool_]

#: Robot movement point codes (int8): 0 ok, then why a free cell is no movement point for
#: the robot. 1-3 are the IK's own codes (kinematics.REASONS).
ARM_COLLISION = 4
POINT_REASONS = ("ok", "unreachable", "joint-limit", "singular", "arm-collision")
#: Spin samples about the tool's z for ``spin: free`` (degrees apart).
SPIN_STEP_DEG = 30.0
#: Most turn of the tool frame along one linear move (degrees).
MAX_TURN_DEG = 45.0
#: Cost of a joint move (a branch change) in the ladder, radians of joint motion.
JOINT_MOVE_PENALTY = 20.0
#: Ladder searches after removing failed edges, before giving up.
MAX_ROUNDS = 24


@dataclass(frozen=True)
class ArmFailure:
    """Why the arm cannot follow a path.

    Attributes
    ----------
    segment : int
        The first segment (0-based, vertex ``segment`` to ``segment + 1``) or vertex (for
        ``kind="vertex"``) where it fails.
    kind : {"vertex", "segment"}
    reason : str
        In words: ``"unreachable"``, ``"joint-limit"``, ``"singular"``, ``"arm-collision"``
        for a vertex; for a segment what the last certificate said.
    """

    segment: int
    kind: str
    reason: str


@dataclass(frozen=True, eq=False)
class ArmPath:
    """The arm's configurations along a path, certified.

    Attributes
    ----------
    joints : (P, 6) float64
        The configuration at each vertex, radians.
    flags : (P, 3) bool
        ``shoulder`` (front), ``elbow`` (up), ``wrist`` (flip) of each configuration.
    spin_deg : (P,) float64
        The tool's turn about its own z at each vertex (0 for ``spin: fixed``).
    tilt_deg : (P,) float64
        The tilt of the tool axis from the requested one at each vertex.
    motions : tuple of str
        Per segment ``"linear"`` (the TCP follows the segment) or ``"joint"`` (joint
        interpolation between the two vertices' joints).
    min_link_clearance : float
        Certified least clearance of every link and the tool mesh over every motion.
    samples : int
        Configurations checked by the certificates.
    seconds : float
        Wall time of the search and the certificates.
    """

    joints: F64
    flags: B
    spin_deg: F64
    tilt_deg: F64
    motions: tuple[str, ...]
    min_link_clearance: float
    samples: int
    seconds: float
    rounds: int = 1
    failures: tuple[ArmFailure, ...] = field(default_factory=tuple)


def _rz(deg: F64) -> F64:
    a = np.radians(np.asarray(deg, np.float64))
    c, s = np.cos(a), np.sin(a)
    out = np.zeros(a.shape + (3, 3))
    out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = c, -s, s, c
    out[..., 2, 2] = 1.0
    return out


def _axis_rotation(axis: F64, deg: float) -> F64:
    k = np.asarray(axis, np.float64) / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    a = math.radians(deg)
    return np.eye(3) + math.sin(a) * kx + (1 - math.cos(a)) * (kx @ kx)


def _tool_polyhedron(kind: str, size: F64, tcp: F64) -> tuple[F64, I64]:
    """A closed mesh holding the scene's tool, in the flange frame (for joint moves)."""
    if kind == "sphere":
        ico = trimesh.creation.icosphere(subdivisions=2)
        v, f = np.asarray(ico.vertices), np.asarray(ico.faces, np.int64)
        # circumscribe: every face plane at least the radius from the centre
        tri = v[f]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        inr = np.abs(np.einsum("ij,ij->i", n / np.linalg.norm(n, axis=1)[:, None],
                               tri[:, 0])).min()
        v = v * (float(size[0]) / inr) * (1 + 1e-9)
    else:
        box = trimesh.creation.box(extents=2 * np.asarray(size, np.float64))
        v, f = np.asarray(box.vertices), np.asarray(box.faces, np.int64)
    # the tool translates only (scene axes) but the flange turns: hold it in its own
    # circumscribing ball's polyhedron when it is a box
    if kind != "sphere":
        r = float(np.linalg.norm(size))
        return _tool_polyhedron("sphere", np.array([r]), tcp)
    return v @ tcp[:3, :3].T + tcp[:3, 3], f


#: Clearances beyond the margin a motion's certificate is asked for first (metres).
REPORT_MARGINS = (0.01, 0.002)
#: certify_linear_motion's chord: the controller's path within this of the certified one.
CHORD = 1e-4
#: A body whose sphere bound is at most this above the margin is measured by python-fcl.
EXACT_BELOW = 2e-3


def _hybrid(collider: ArmCollider, q: F64, margin: float) -> F64:
    """(N, n_bodies) clearance lower bounds: sphere bounds, python-fcl for the low ones.

    Both are valid lower bounds of each body's distance, so the motion certificate may use
    either; the exact distance is taken only where the sphere bound leaves no room.
    """
    q = np.asarray(q, np.float64).reshape(-1, 6)
    lb = collider.body_bounds(q)
    low = lb <= margin + EXACT_BELOW
    rows = np.flatnonzero(low.any(axis=1))
    if len(rows):
        exact = collider.clearances(q[rows], only=low[rows])
        lb[rows] = np.where(low[rows], np.maximum(lb[rows], exact), lb[rows])
    return lb


def _clearances_at(collider: ArmCollider, margin: float) -> Callable[[F64], F64]:
    """The certificate's clearance function for one margin (see :func:`_hybrid`)."""

    def clear(q: F64) -> F64:
        return _hybrid(collider, q, margin)

    return clear


class Arm:
    """A scene's robot against the scene's obstacles.

    Parameters
    ----------
    spec : RobotSpec
        The scene's ``robot`` entry.
    world : World
        The scene's collision world.
    margin : float, optional
        Clearance every link and the tool mesh must keep (metres, default 0).
    spin_step_deg : float, optional
        Spin samples for ``spin: free``.
    """

    def __init__(self, spec: RobotSpec, world: World, *, margin: float = 0.0,
                 spin_step_deg: float = SPIN_STEP_DEG) -> None:
        self.spec = spec
        self.world = world
        self.margin = float(margin)
        model = spec.robot_model
        self.kin = Kinematics(model, tcp=spec.tcp)
        self.base = spec.base
        self.base_inv = invert_pose(self.base)
        tool = spec.tool_mesh_arrays()
        self.collider = ArmCollider(self.kin, world, base=self.base, tool_mesh=tool,
                                    margin=self.margin)
        self.bound = MotionBound.from_model(model, tool_vertices=None if tool is None
                                            else tool[0])
        self._joint_collider: ArmCollider | None = None
        self._joint_bound: MotionBound | None = None
        spins = (np.arange(0.0, 360.0, spin_step_deg) if spec.spin == "free"
                 else np.zeros(1))
        spins = np.where(spins > 180.0, spins - 360.0, spins)
        r0 = spec.tool_rotation
        rots, spin, tilt = [], [], []
        tilts = [(np.array([1.0, 0.0, 0.0]), 0.0)]
        if spec.tilt_deg > 0:
            tilts += [(np.array([math.cos(a), math.sin(a), 0.0]), spec.tilt_deg)
                      for a in np.radians([0.0, 90.0, 180.0, 270.0])]
        for axis, t in tilts:
            rt = _axis_rotation(axis, t) if t else np.eye(3)
            for s in spins:
                rots.append(r0 @ rt @ _rz(np.array(s)))
                spin.append(s)
                tilt.append(t)
        #: (K, 3, 3) the allowed tool frames in the scene; spin and tilt of each
        self.rotations = np.stack(rots)
        self.spin = np.asarray(spin, np.float64)
        self.tilt = np.asarray(tilt, np.float64)
        rel = np.einsum("aji,bjk->abik", self.rotations, self.rotations)
        cos = np.clip((np.trace(rel, axis1=2, axis2=3) - 1) / 2, -1.0, 1.0)
        #: (K, K) degrees between the tool frames
        self.turn = np.degrees(np.arccos(cos))

    @property
    def n_orientations(self) -> int:
        """How many tool frames a position may take (spins x tilts)."""
        return len(self.rotations)

    # ------------------------------------------------------------------ poses

    def poses(self, points: F64) -> F64:
        """(M, K, 4, 4) TCP poses in the base frame: every point in every allowed frame."""
        p = np.asarray(points, np.float64).reshape(-1, 3)
        out = np.zeros((len(p), self.n_orientations, 4, 4))
        out[:, :, :3, :3] = self.rotations[None]
        out[:, :, :3, 3] = p[:, None]
        out[:, :, 3, 3] = 1.0
        return self.base_inv @ out

    def _solve(self, points: F64) -> tuple[F64, NDArray[np.int8]]:
        """IK of every point in every frame: q (M, K, 8, 6), status (M, K, 8)."""
        poses = self.poses(points)
        m, k = poses.shape[:2]
        sol = self.kin.inverse(poses.reshape(-1, 4, 4))
        return sol.q.reshape(m, k, 8, 6), sol.status.reshape(m, k, 8)

    # ------------------------------------------------------------------ movement points

    def point_status(self, points: F64, *, exact: bool = False) -> NDArray[np.int8]:
        """Whether tool positions are movement points for the robot.

        Parameters
        ----------
        points : (M, 3) float64
            TCP positions in the scene.
        exact : bool, optional
            Decide configurations the screening refuses by python-fcl (default False:
            the screening alone, conservative).

        Returns
        -------
        (M,) int8
            0 ok, else the reason's code in :data:`POINT_REASONS`: ``unreachable`` (no
            branch), ``joint-limit`` (only beyond the limits), ``singular`` (only near a
            singularity), ``arm-collision`` (valid branches, none clear).
        """
        q, status = self._solve(points)
        m = len(q)
        valid = (status == OK).reshape(m, -1)
        out = np.full(m, UNREACHABLE, np.int8)
        st = status.reshape(m, -1)
        out[(st == JOINT_LIMIT).any(axis=1)] = JOINT_LIMIT
        out[(st == SINGULAR).any(axis=1)] = SINGULAR
        out[valid.any(axis=1)] = ARM_COLLISION
        qq = q.reshape(m, -1, 6)
        # Strategy: rounds; each screens, for every point still undecided, its next valid
        # candidate (most points pass with their first)
        todo = np.flatnonzero(valid.any(axis=1))
        nxt = np.zeros(m, np.int64)
        while len(todo):
            rows = valid[todo]
            cols = np.argmax(rows & (np.arange(rows.shape[1])[None] >= nxt[todo, None]),
                             axis=1)
            have = rows[np.arange(len(todo)), cols] & (cols >= nxt[todo])
            todo, cols = todo[have], cols[have]
            if not len(todo):
                break
            if exact:
                clear, _ = self.collider.check(qq[todo, cols])
            else:
                scr = self.collider.screen(qq[todo, cols])
                clear = scr.clear
                # a refused body b rides on joints 1..b only: every candidate of the cell
                # with the same first b joints (other spins turn joint 6 alone) fails too
                fail = np.flatnonzero(~clear)
                if len(fail):
                    b = np.minimum(self.collider.frame[scr.body[fail]], 6)
                    rows, picked = todo[fail], qq[todo[fail], cols[fail]]
                    same = np.abs(qq[rows] - picked[:, None, :]) < 1e-9     # (F, C, 6)
                    lead = np.arange(6)[None, None, :] < b[:, None, None]
                    valid[rows] &= ~np.all(same | ~lead, axis=2)
            out[todo[clear]] = OK
            nxt[todo] = cols + 1
            todo = todo[~clear]
        return out

    # ------------------------------------------------------------------ the ladder

    def _rungs(self, points: F64) -> tuple[list[F64], list[I64], list[I64], NDArray[np.int8]]:
        """Per vertex the valid, clear nodes: configs (n, 6), slot (n,), frame (n,)."""
        q, status = self._solve(points)
        m, k = q.shape[:2]
        valid = status == OK
        idx = np.argwhere(valid)
        clear = np.zeros(valid.shape, bool)
        if len(idx):
            cfg = q[idx[:, 0], idx[:, 1], idx[:, 2]]
            ok = self.collider.screen(cfg).clear
            # vertices the screening refuses entirely: the exact check decides
            hit = np.zeros(m, bool)
            np.logical_or.at(hit, idx[ok, 0], True)
            again = ~hit[idx[:, 0]]
            if again.any():
                sub = np.flatnonzero(again)
                ok[sub] = self.collider.check(cfg[sub])[0]
            clear[idx[ok, 0], idx[ok, 1], idx[ok, 2]] = True
        reason = np.full(m, UNREACHABLE, np.int8)
        reason[(status == JOINT_LIMIT).reshape(m, -1).any(axis=1)] = JOINT_LIMIT
        reason[(status == SINGULAR).reshape(m, -1).any(axis=1)] = SINGULAR
        reason[valid.reshape(m, -1).any(axis=1)] = ARM_COLLISION
        reason[clear.reshape(m, -1).any(axis=1)] = OK
        configs, slots, frames = [], [], []
        for i in range(m):
            kk, ss = np.nonzero(clear[i])
            configs.append(q[i, kk, ss])
            slots.append(ss.astype(np.int64))
            frames.append(kk.astype(np.int64))
        return configs, slots, frames, reason

    def _carry(self, prev: F64, nxt: F64) -> tuple[F64, B]:
        """Equivalents of configs ``nxt`` (n, 6) nearest each ``prev`` (m, 6) within limits.

        Returns (m, n, 6) configurations and (m, n) within-limits flags.
        """
        lo, hi = self.kin.model.lower, self.kin.model.upper
        d = prev[:, None, :] - nxt[None, :, :]
        q = nxt[None] + 2 * np.pi * np.round(d / (2 * np.pi))
        # Strategy: a step of 2 pi back inside the limits where the nearest lies outside
        q = np.where(q > hi, q - 2 * np.pi, q)
        q = np.where(q < lo, q + 2 * np.pi, q)
        ok = np.all((q >= lo - 1e-12) & (q <= hi + 1e-12), axis=2)
        return q, ok

    def _ladder(self, configs: list[F64], slots: list[I64], frames: list[I64],
                banned: set[tuple[int, ...]], joint_ok: set[int],
                start: F64 | None) -> tuple[list[int], list[F64], list[str]] | int:
        """Viterbi over the rungs.

        Returns the nodes, the realised configurations and the motions, or the first
        vertex no node reaches (an int).
        """
        p = len(configs)
        n0 = len(configs[0])
        if start is None:
            cost = np.zeros(n0)
            real = configs[0].copy()
        else:
            qc, ok = self._carry(start[None], configs[0])
            real = qc[0]
            cost = np.where(ok[0], np.abs(real - start).sum(axis=1), np.inf)
        back: list[tuple[I64, NDArray[np.str_]]] = []
        reals = [real]
        for i in range(p - 1):
            nxt = configs[i + 1]
            q, within = self._carry(real, nxt)                    # (m, n, 6)
            step = np.abs(q - real[:, None, :]).sum(axis=2)       # (m, n)
            same = slots[i][:, None] == slots[i + 1][None, :]
            turn = self.turn[frames[i][:, None], frames[i + 1][None, :]]
            linear = within & same & (turn <= MAX_TURN_DEG + 1e-9)
            for ban in banned:  # (segment, slot, slot) or (segment, slot, frame, slot, frame)
                if ban[0] != i:
                    continue
                if len(ban) == 3:
                    linear &= ~((slots[i][:, None] == ban[1])
                                & (slots[i + 1][None, :] == ban[2]))
                else:
                    linear &= ~((slots[i][:, None] == ban[1]) & (frames[i][:, None] == ban[2])
                                & (slots[i + 1][None, :] == ban[3])
                                & (frames[i + 1][None, :] == ban[4]))
            total = np.where(linear, cost[:, None] + step + 1e-3 * turn, np.inf)
            kind = np.full(total.shape, "linear")
            if i in joint_ok:
                jt = np.where(within, cost[:, None] + step + JOINT_MOVE_PENALTY, np.inf)
                use = jt < total
                total = np.where(use, jt, total)
                kind = np.where(use, "joint", kind)
            arg = np.argmin(total, axis=0)
            cols = np.arange(len(nxt))
            cost = total[arg, cols]
            real = q[arg, cols]
            reals.append(real)
            back.append((arg, kind[arg, cols]))
            if not np.isfinite(cost).any():
                return i + 1
        node = int(np.argmin(cost))
        nodes = [node]
        motions: list[str] = []
        for arg, kind in reversed(back):
            motions.append(str(kind[node]))
            node = int(arg[node])
            nodes.append(node)
        nodes.reverse()
        motions.reverse()
        return nodes, [reals[i][n] for i, n in enumerate(nodes)], motions

    # ------------------------------------------------------------------ certificates

    def clearances(self, q: F64) -> F64:
        """Per-body clearance lower bounds: the screening's, python-fcl's where too low."""
        return _hybrid(self.collider, q, self.margin)

    def _joint_checker(self) -> tuple[ArmCollider, MotionBound]:
        """A collider with the scene's tool on the TCP too (joint moves leave the segment)."""
        if self._joint_collider is None:
            spec = self.spec
            tv, tf = _tool_polyhedron(self.world.real_tool.kind,
                                      np.asarray(self.world.real_tool.size, np.float64)
                                      + self.world.safety_margin, spec.tcp)
            extra = spec.tool_mesh_arrays()
            if extra is not None:
                tf = np.concatenate([tf, extra[1] + len(tv)])
                tv = np.concatenate([tv, extra[0]])
            self._joint_collider = ArmCollider(self.kin, self.world, base=self.base,
                                               tool_mesh=(tv, tf), margin=self.margin)
            self._joint_bound = MotionBound.from_model(self.kin.model, tool_vertices=tv)
        assert self._joint_bound is not None
        return self._joint_collider, self._joint_bound

    def _on_branch(self, qs: F64, pose0: F64, pose1: F64, slot: int) -> str:
        """'' when the samples ``qs`` stay on branch ``slot``, within limits, non-singular."""
        lo, hi = self.kin.model.lower, self.kin.model.upper
        if np.any(qs < lo - 1e-9) or np.any(qs > hi + 1e-9):
            return "joint-limit"
        # the samples' own poses (they lie on the line): their IK must give them back
        sol = self.kin.inverse(self.kin.tcp_pose(qs), reference=qs)
        st = sol.status[:, slot]
        qb = sol.q[:, slot]
        same = np.all(np.abs(np.angle(np.exp(1j * (qb - qs)))) < 1e-5, axis=1)
        if not same.all():
            return "branch-jump"
        if np.any(st == SINGULAR):
            return "singular"
        if np.any(st != OK):
            return "joint-limit"
        return ""

    def _levels(self) -> list[float]:
        """The margins a certificate is asked for in turn, highest first.

        The report's least clearance is the first it proves: the bisection stops as soon as
        an interval clears the margin it was asked for.
        """
        return [self.margin + m for m in REPORT_MARGINS] + [self.margin]

    def certify_segment(self, q0: F64, q1: F64, p0: F64, p1: F64, r0: F64, r1: F64,
                        slot: int, motion: str) -> tuple[MotionCertificate, str]:
        """Certify one motion; returns the certificate and '' or the reason it fails.

        The certificate is asked first for :data:`REPORT_MARGINS` beyond the margin, then
        for the margin itself: its ``min_clearance`` is a certified lower bound, the
        tightest of those levels it proves.
        """
        if motion == "joint":
            coll, bound = self._joint_checker()
            cert = None
            for level in self._levels():
                cert = certify_joint_motion(q0, q1, _clearances_at(coll, level), bound,
                                            margin=level)
                if cert.certified:
                    break
            assert cert is not None
            return cert, "" if cert.certified else f"arm-collision ({cert.reason})"
        t0, t1 = np.eye(4), np.eye(4)
        t0[:3, :3], t0[:3, 3] = r0, p0
        t1[:3, :3], t1[:3, 3] = r1, p1
        b0, b1 = self.base_inv @ t0, self.base_inv @ t1
        levels = self._levels()
        first = levels[0]
        cert, qs = certify_linear_motion(self.kin, q0, b0, b1,
                                         _clearances_at(self.collider, first),
                                         self.bound, margin=first, chord=CHORD)
        if cert.reason == "ik":
            return cert, "unreachable"
        for level in levels[1:]:
            if cert.certified:
                break
            # the same IK samples, a lower level (as certify_linear_motion does it)
            c = certify_path(qs, _clearances_at(self.collider, level), self.bound,
                             margin=level + CHORD)
            cert = replace(c, min_clearance=c.min_clearance - CHORD)
        why = self._on_branch(qs, b0, b1, slot)
        if not why and np.abs(np.angle(np.exp(1j * (qs[-1] - q1)))).max() > 1e-6:
            why = "branch-jump"
        if not why and np.abs(qs[-1] - q1).max() > 1e-6:
            why = "joint-limit"  # the controller arrives at another equivalent of joint 4/6
        if not why and not cert.certified:
            why = "arm-collision"
        return cert, why

    # ------------------------------------------------------------------ follow

    def follow(self, path: F64, *, joint_ok: set[int] | None = None,
               start: F64 | None = None, deadline: float | None = None
               ) -> ArmPath | ArmFailure:
        """Configurations along a tool path, every motion certified.

        Parameters
        ----------
        path : (P, 3) float64
            The tool path's vertices (TCP positions in the scene).
        joint_ok : set of int, optional
            Segments where a joint move may change the branch (default: every segment).
        start : (6,) float64, optional
            The configuration before the path (its joint motion is minimised too).
        deadline : float, optional
            ``time.perf_counter()`` value after which the search gives up.

        Returns
        -------
        ArmPath or ArmFailure
        """
        t_start = time.perf_counter()
        path = np.asarray(path, np.float64).reshape(-1, 3)
        configs, slots, frames, reason = self._rungs(path)
        bad = np.flatnonzero(reason != OK)
        if len(bad):
            i = int(bad[0])
            return ArmFailure(i, "vertex", POINT_REASONS[int(reason[i])])
        joints = set(range(len(path) - 1)) if joint_ok is None else set(joint_ok)
        banned: set[tuple[int, ...]] = set()
        checked: dict[tuple[int, ...], tuple[MotionCertificate, str]] = {}
        failures: list[ArmFailure] = []
        samples = 0
        for rounds in range(1, MAX_ROUNDS + 1):
            found = self._ladder(configs, slots, frames, banned, joints, start)
            if isinstance(found, int):
                seg = found - 1
                last = [f for f in failures if f.segment == seg]
                return ArmFailure(seg, "segment", last[-1].reason if last else
                                  "no branch of the arm follows this segment")
            nodes, qs, motions = found
            worst = math.inf
            failed = False
            for i, motion in enumerate(motions):
                a, b = nodes[i], nodes[i + 1]
                key = (i, int(slots[i][a]), int(frames[i][a]), int(slots[i + 1][b]),
                       int(frames[i + 1][b]), int(motion == "joint"))
                if key not in checked:
                    cert, why = self.certify_segment(
                        qs[i], qs[i + 1], path[i], path[i + 1], self.rotations[frames[i][a]],
                        self.rotations[frames[i + 1][b]], int(slots[i][a]), motion)
                    checked[key] = (cert, why)
                    samples += cert.samples
                cert, why = checked[key]
                if why:
                    failures.append(ArmFailure(i, "segment", why))
                    if motion == "joint":
                        joints.discard(i)
                    elif why == "joint-limit":  # joint 6's equivalents: this spin pair only
                        banned.add(key[:5])
                    else:  # the arm's links or the branch: every spin of the branch pair
                        banned.add((i, int(slots[i][a]), int(slots[i + 1][b])))
                    failed = True
                    break
                worst = min(worst, cert.min_clearance)
            if deadline is not None and time.perf_counter() > deadline and failed:
                return ArmFailure(failures[-1].segment, "segment", failures[-1].reason)
            if failed:
                continue
            q = np.stack(qs)
            fr = np.array([frames[i][n] for i, n in enumerate(nodes)], np.int64)
            secs = time.perf_counter() - t_start
            return ArmPath(joints=q, flags=self.kin.flags(q), spin_deg=self.spin[fr].copy(),
                           tilt_deg=self.tilt[fr].copy(), motions=tuple(motions),
                           min_link_clearance=float(worst), samples=samples, seconds=secs,
                           rounds=rounds, failures=tuple(failures))
        f = failures[-1]
        return ArmFailure(f.segment, "segment", f.reason)

    # ------------------------------------------------------------------ messages

    def target_problem(self, point: F64) -> str:
        """Words for a target position no branch serves ('' when one does)."""
        code = int(self.point_status(np.asarray(point, np.float64)[None], exact=True)[0])
        if code == OK:
            return ""
        label = self.spec.label
        rx, ry, rz = (float(v) for v in self.spec.rotation_deg)
        pointing = ("with the tool pointing down" if np.allclose(
            self.spec.tool_rotation[:, 2], [0, 0, -1], atol=1e-9)
            else f"with the tool at rotation_deg [{rx:g}, {ry:g}, {rz:g}]")
        if code == UNREACHABLE:
            dist, reach = self.kin.shoulder_reach(self.poses(np.asarray(point)[None])[0])
            d = float(dist.min())
            if d > reach:
                return (f"out of the {label}'s reach {pointing} ({d:.2f} m from the "
                        f"shoulder, reach {reach:.2f} m)")
            least = self.kin.least_reach()
            if d < least:
                return (f"too close to the {label}'s shoulder {pointing} ({d:.2f} m from "
                        f"it, the least reach {least:.2f} m)")
            return (f"no pose of the {label} reaches it {pointing} (the wrist centre is "
                    f"{d:.2f} m from the shoulder, reach {reach:.2f} m)")
        if code == JOINT_LIMIT:
            return f"the {label} reaches it {pointing} only beyond its joint limits"
        if code == SINGULAR:
            return (f"the {label} reaches it {pointing} only at or near a singularity "
                    "(within the kinematics' thresholds)")
        return f"every pose of the {label} that reaches it {pointing} hits an obstacle"

    def check_base(self) -> str:
        """'' when the static base link is clear of the obstacles, else words."""
        c = self.collider.clearances(np.zeros((1, 6)))[0, 0]
        if c <= self.margin:
            return f"the {self.spec.label}'s base link lies in an obstacle"
        return ""


def require_arm(arm: Arm, targets: F64, fields: list[str]) -> None:
    """Raise RobotError naming the first target no branch serves, or the base pose."""
    why = arm.check_base()
    if why:
        raise RobotError(why, field="robot.base")
    for p, f in zip(np.asarray(targets, np.float64).reshape(-1, 3), fields, strict=True):
        why = arm.target_problem(p)
        if why:
            raise RobotError(why, field=f)
