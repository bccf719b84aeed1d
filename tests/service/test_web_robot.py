"""The arm in the workbench (a real browser, as test_web.py): a robot scene built from the
form, a plan drawn with the arm at any vertex (link poses checked against the API's forward
kinematics), played through, and the cells the arm cannot serve coloured by reason."""

from __future__ import annotations

import httpx
import numpy as np

from tests.service import test_web as web

# the browser, the server and the page of test_web.py (its fixtures, shared)
browser, server, session = web.browser, web.server, web.session
Session = web.Session

TARGETS = [[0.5, 0.3, 0.5], [0.1, -0.5, 0.5], [-0.4, -0.3, 0.3]]


def build_robot_scene(s: Session) -> dict:
    for key, value in (("min", (-1.2, -1.2, 0.0)), ("max", (1.2, 1.2, 1.2))):
        for axis, v in zip("xyz", value, strict=True):
            s.page.locator(f"#ws-{key}-{axis}").fill(str(v))
    s.tid("pitch-input").fill("0.2")
    s.tid("tool-radius-input").fill("0.02")
    s.page.wait_for_function("() => document.querySelectorAll('#robot-select option').length >= 3")
    s.tid("robot-select").select_option("khi-rs007n")
    s.page.locator("#robot-tcp-z").fill("0.1")
    s.page.locator("#robot-spin").check()
    # a box beside the arm (primitives come with examples and recordings; set here directly)
    s.page.evaluate("window.antpath.scenes.primitives.push({box: {min: [0.3, -0.1, 0.0], "
                    "max: [0.5, 0.1, 0.3]}}); window.antpath.scenes.changed()")
    s.tid("build-scene").click()
    s.wait("document.body.dataset.sceneId && document.querySelector('#status')"
           ".textContent === 'scene built'")
    scene = httpx.get(f"{s.base}/scenes/{s.page.evaluate('document.body.dataset.sceneId')}")
    return scene.json()


def test_the_arm_at_every_vertex_played_and_its_blocked_cells(session: Session) -> None:
    s = session
    scene = build_robot_scene(s)
    robot = scene["document"]["robot"]
    assert robot["model"] == "khi-rs007n" and robot["orientation"]["spin"] == "free"
    assert robot["tcp"]["position"] == [0.0, 0.0, 0.1]
    s.page.evaluate(f"window.antpath.targets.set({TARGETS})")
    before = s.shot("robot-scene")
    s.tid("plan-button").click()
    s.wait("document.body.dataset.planId && document.body.dataset.armReady", timeout=240_000)
    plan = httpx.get(f"{s.base}/plans/{s.page.evaluate('document.body.dataset.planId')}").json()
    result = plan["result"]
    joints = result["joints"]
    assert len(joints) == len(result["waypoints"]) >= 2
    at0 = s.shot("arm-vertex-1")
    assert np.abs(at0 - before).mean() > 1, "the arm was not drawn"
    # every link where the API's forward kinematics puts it, at every vertex
    fk = httpx.post(f"{s.base}/robots/khi-rs007n/fk",
                    json={"joints": joints, "base": robot["base"], "tcp": robot["tcp"]}).json()
    for k in range(len(joints)):
        s.tid("arm-vertex").fill(str(k))
        s.wait(f"document.body.dataset.armVertex === '{k}'")
        drawn = s.page.evaluate("window.antpath.plans.arm.bodies.map((g) => g.matrix.elements)")
        for i, m in enumerate(drawn):
            want = np.array(fk["poses"][k][i])
            assert np.allclose(np.array(m).reshape(4, 4).T, want, atol=1e-9), (k, i)
    last = s.shot("arm-last-vertex")
    assert np.abs(last - at0).mean() > 0.2, "the arm did not move between vertices"
    assert s.tid("arm-state").inner_text().startswith(f"vertex {len(joints)}/{len(joints)}")
    # play: through the motion to the last vertex (1 s per segment without a timing)
    s.tid("arm-vertex").fill("0")
    s.tid("arm-play").click()
    s.wait("document.body.dataset.armPlayed === '1'", timeout=60_000)
    assert s.page.evaluate("document.body.dataset.armVertex") == str(len(joints) - 1)
    # the cells the arm cannot serve, by reason, as the API counts them
    s.tid("show-robot-blocked").check()
    s.wait(f"document.body.dataset.robotPoints === '{scene['id']}'", timeout=240_000)
    api = httpx.get(f"{s.base}/scenes/{scene['id']}/robot-points", timeout=240).json()
    shown = s.page.evaluate("window.antpath.view.robotBlockedCounts")
    assert shown == {k: len(v) for k, v in api["points"].items() if v}
    assert shown.get("unreachable", 0) > 0
    blocked = s.shot("robot-blocked")
    assert np.abs(blocked - last).mean() > 0.2, "the robot-blocked cells did not show"


def test_a_recorded_robot_plan_opens_with_its_arm(session: Session, server: str,
                                                   tmp_path) -> None:
    s = session
    doc = {"workspace": {"min": [-1.2, -1.2, 0.0], "max": [1.2, 1.2, 1.2]}, "pitch": 0.2,
           "tool": {"sphere": 0.02},
           "obstacles": [{"box": {"min": [0.3, -0.1, 0.0], "max": [0.5, 0.1, 0.3]}}],
           "robot": {"model": "khi-rs007n", "tcp": {"position": [0, 0, 0.1]},
                     "orientation": {"rotation_deg": [180, 0, 0], "spin": "free"}}}
    scene = httpx.post(f"{server}/scenes", json=doc, timeout=120).json()
    plan = httpx.post(f"{server}/plans", params={"wait": 240}, timeout=300,
                      json={"scene_id": scene["id"], "waypoints": TARGETS[:2], "seed": 2}).json()
    assert plan["status"] == "done", plan
    run = tmp_path / "robot.mcap"
    run.write_bytes(httpx.get(f"{server}/runs/{plan['id']}.mcap").content)
    s.tid("replay-input").set_input_files(str(run))
    s.wait("document.body.dataset.replay === 'ok' && document.body.dataset.armReady")
    assert s.tid("robot-select").input_value() == "khi-rs007n"
    n = len(plan["result"]["joints"])
    assert s.page.locator("#arm-vertex").get_attribute("max") == str(n - 1)
    assert s.page.evaluate("window.antpath.plans.arm.bodies.every((g) => g.visible)")
    s.shot("recorded-arm")


def test_a_robot_zip_uploaded_from_the_page_is_selected_or_refused(session: Session,
                                                                   tmp_path) -> None:
    from tests.service.test_api_robots import rs007n_files, zipped

    s = session
    bad = tmp_path / "broken.zip"
    files = rs007n_files()
    del files["arm/meshes/RS007N_J2.stl"]
    bad.write_bytes(zipped(files))
    s.tid("robot-upload").set_input_files(str(bad))
    s.page.wait_for_function("() => document.querySelector('[data-err=robot]').textContent")
    err = s.page.locator("[data-err=robot]").inner_text()
    assert err.startswith("broken.zip: ") and "RS007N_J2.stl' is missing" in err
    good = tmp_path / "arm.zip"
    good.write_bytes(zipped(rs007n_files()))
    s.tid("robot-upload").set_input_files(str(good))
    s.wait("document.body.dataset.robotUploaded")
    rid = s.page.evaluate("document.body.dataset.robotUploaded")
    assert s.tid("robot-select").input_value() == rid
    assert s.page.evaluate("window.antpath.scenes.document().robot.robot_id") == rid
