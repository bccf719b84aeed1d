"""Cycle time with a robot (issue 25): toppra's time-optimal parametrization of the arm's
joint path, checked against an independent phase-plane integration and the limits."""

from __future__ import annotations

import numpy as np
import pytest

import antpath
from antpath.geometry.errors import AntpathError
from antpath.geometry.robot.kinematics import Kinematics
from antpath.service.cli.commands.demo import RS013N_TARGETS
from antpath.service.execution.robot_timing import joint_path
from bench.topp_reference import cycle_time


@pytest.fixture(scope="module")
def planned() -> tuple[dict, object]:
    planner = antpath.Planner(antpath.example("rs013n"))
    report = planner.plan(list(RS013N_TARGETS), mode="manual", seed=5, trajectory=0.02)
    return dict(report.to_doc()), planner.scene.robot


def test_a_robot_plan_has_its_time_optimal_timing(planned: tuple[dict, object]) -> None:
    doc, spec = planned
    timing = doc["timing"]
    n = len(doc["waypoints"])
    assert len(timing["segment_times_s"]) == n - 1 and min(timing["segment_times_s"]) > 0
    assert timing["cycle_time_s"] == pytest.approx(sum(timing["segment_times_s"]), rel=1e-9)
    assert timing["stops"][0] == 0 and timing["stops"][-1] == n - 1
    # the same joint path, an independent algorithm: within 5 %
    model = spec.robot_model
    kin = Kinematics(model, tcp=spec.tcp)
    flags = [(c["shoulder"], c["elbow"], c["wrist"]) for c in doc["configuration"]]
    path = joint_path(kin, np.asarray(doc["joints"]), flags, doc["motions"])
    ref = cycle_time(path.s, path.q, path.vertex[timing["stops"]], velocity=model.velocity,
                     acceleration=model.acceleration, tcp_speed=spec.tcp_speed)
    assert timing["cycle_time_s"] == pytest.approx(ref, rel=0.05)


def test_the_trajectory_keeps_every_limit(planned: tuple[dict, object]) -> None:
    doc, spec = planned
    t = np.asarray(doc["trajectory"]["t"])
    q = np.asarray(doc["trajectory"]["joints"])
    assert t[0] == 0.0 and t[-1] == pytest.approx(doc["timing"]["cycle_time_s"])
    assert np.all(np.diff(t) > 0) and np.all(np.diff(t)[:-1] == pytest.approx(0.02))
    joints = np.asarray(doc["joints"])
    np.testing.assert_allclose(q[0], joints[0], atol=1e-6)
    np.testing.assert_allclose(q[-1], joints[-1], atol=1e-6)
    model = spec.robot_model
    assert np.all(q >= model.lower - 1e-9) and np.all(q <= model.upper + 1e-9)
    v = np.abs(np.diff(q, axis=0) / np.diff(t)[:, None])
    assert np.all(v <= model.velocity * 1.01 + 1e-9)


def test_bad_trajectory_requests_name_the_field(planned: tuple[dict, object]) -> None:
    with pytest.raises(AntpathError) as e:  # no robot
        antpath.Planner(antpath.example("rs010n")).plan(
            [(0.425, -0.325, 0.325), (0.925, -0.325, 0.275)], seed=1, trajectory=0.1)
    assert e.value.field == "trajectory" and "robot" in str(e.value)
    planner = antpath.Planner(antpath.example("rs013n"))
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(AntpathError) as e:
            planner.plan(list(RS013N_TARGETS), seed=5, trajectory=bad)
        assert e.value.field == "trajectory"
    with pytest.raises(AntpathError) as e:  # over a million samples
        planner.plan(list(RS013N_TARGETS), mode="manual", seed=5, trajectory=1e-7)
    assert e.value.field == "trajectory" and "samples" in str(e.value)


def test_objective_time_orders_by_the_arms_travel_time() -> None:
    planner = antpath.Planner(antpath.example("rs013n"))
    by_length = planner.plan(list(RS013N_TARGETS), mode="auto", seed=5).to_doc()
    by_time = planner.plan(list(RS013N_TARGETS), mode="auto", seed=5,
                           objective="time").to_doc()
    assert by_time["order"] != by_length["order"]
    assert by_time["timing"]["cycle_time_s"] <= by_length["timing"]["cycle_time_s"]
    assert by_length["length"] <= by_time["length"] + 1e-9  # the length's own optimum


@pytest.mark.parametrize(("example", "mode", "preset"), [
    ("rs010n", "auto", "default"),   # no robot
    ("rs013n", "manual", "default"),  # no order to choose
])
def test_objective_time_needs_a_robot_and_auto_mode(example: str, mode: str,
                                                    preset: str) -> None:
    planner = antpath.Planner(antpath.example(example))
    targets = list(RS013N_TARGETS) if example == "rs013n" else [
        (0.425, -0.325, 0.325), (0.925, -0.325, 0.275), (0.875, 0.475, 0.375)]
    with pytest.raises(AntpathError) as e:
        planner.plan(targets, mode=mode, preset=preset, seed=1, objective="time")
    assert e.value.field == "objective" and "\n" not in str(e.value)
