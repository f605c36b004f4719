"""Recordings and videos of the physics twin: 3-D scene, body poses, controllers, video frames (short horizons)."""

import imageio.v2 as imageio
import numpy as np
import pytest

import twin
from twin.cli import main
from twin.domains.warehouse import scripted_policy
from twin.viz.reader import entity_rows
from twin.viz.recorder import EpisodeRecorder
from twin.viz.scene3d import body_path
from twin.viz.video import NoGLBackend, VideoWriter, gl_context

TICKS = 3
POSES_EVERY = 3  # does not divide a tick's 22 control periods


def run(env, seed=0):
    policy = scripted_policy(env.domain)
    decision = env.reset_decision(seed)
    while not decision.done:
        decision = env.step_decision(policy.act(decision))
    return decision


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """One scripted warehouse-a twin episode of TICKS ticks, recorded, with mjData snapshots along the way."""
    env = twin.make("warehouse-a", fidelity="physics", horizon=TICKS)
    path = tmp_path_factory.mktemp("twin") / "episode.rrd"
    recorder = EpisodeRecorder(path, env, control_every=POSES_EVERY)
    recorder.attach()
    snapshots = []
    periods = [0]

    def snapshot():  # the control period's count is the drawer's: both start with the recording
        periods[0] += 1
        d = env.domain.arena.data
        snapshots.append((periods[0], d.xpos.copy(), d.xquat.copy()))

    env.domain.control_listeners.append(snapshot)
    last = run(env)
    recorder.close()
    env.domain.control_listeners.remove(snapshot)
    return env, last, recorder.drawer, snapshots, entity_rows(path)


def latest(rows, control_tick):
    before = [r for r in rows if r["control_tick"] <= control_tick]
    return max(before, key=lambda r: r["control_tick"])


def test_body_poses_read_back_equal_mjdata(recorded):
    env, _, drawer, snapshots, rows = recorded
    model = env.domain.arena.model
    logged = {r["control_tick"] for b in drawer.scene.moving for r in rows[body_path(model, b).lstrip("/")]}
    frames = [s for s in snapshots if s[0] in logged]  # every POSES_EVERY periods, and at each tick's end
    assert len(frames) >= 20 and all(k in logged for k in range(0, 22, POSES_EVERY))
    for control_tick, xpos, xquat in frames:
        for b in drawer.scene.moving:
            row = latest(rows[body_path(model, b).lstrip("/")], control_tick)
            # rerun stores poses as float32: equal to mjData's float64 values rounded to float32
            assert row["Transform3D:translation"][0] == np.float32(xpos[b]).tolist()
            w, x, y, z = np.float32(xquat[b]).tolist()
            assert row["Transform3D:quaternion"][0] == [x, y, z, w]
    data = env.domain.arena.data
    for b in drawer.scene.fixed:  # welded to the world: one static pose
        (row,) = rows[body_path(model, b).lstrip("/")]
        assert row["Transform3D:translation"][0] == pytest.approx(data.xpos[b], abs=1e-6)


def test_every_visible_geom_is_drawn_once(recorded):
    env, _, _, _, rows = recorded
    m = env.domain.arena.model
    visible = [g for g in range(m.ngeom) if m.geom_group[g] < 3 and m.geom_rgba[g][3] > 0]
    counts = {"boxes": "Boxes3D:half_sizes", "ellipsoids": "Ellipsoids3D:half_sizes", "capsules": "Capsules3D:radii",
              "cylinders": "Cylinders3D:radii", "planes": "Boxes3D:half_sizes"}
    drawn = 0
    for path, entity in rows.items():
        kind = path.rsplit("/", 1)[-1]
        if path.startswith("world/bodies/") and kind in counts:
            (row,) = entity  # static, logged once
            drawn += len(row[counts[kind]])
    assert drawn == len(visible)
    table = rows[body_path(m, m.geom_bodyid[m.geom("table/top").id]).lstrip("/") + "/boxes"][0]
    assert list(m.geom("table/top").size) in [pytest.approx(h) for h in table["Boxes3D:half_sizes"]]


def test_expected_entities_and_one_frame_per_tick(recorded):
    env, last, drawer, _, rows = recorded
    assert last.t == TICKS
    for path in ["world", "team/reward", "team/return", "world/plans/turtlebot_0", "world/ik/target",
                 "world/events", *(f"timeline/{a}" for a in env.possible_agents)]:
        assert path in rows, f"{path} missing from {sorted(p for p in rows if not p.startswith('world/bodies'))}"
    assert len(rows["team/reward"]) == TICKS
    tick_control = env.domain.team.tick_control
    assert [r["control_tick"] for r in rows["team/reward"]] == [tick_control * (k + 1) for k in range(TICKS)]
    assert rows["team/return"][-1]["Scalars:scalars"] == [pytest.approx(env.engine.episode_return)]
    assert drawer.control_tick == TICKS * env.domain.team.tick_control
    plan = rows["world/plans/turtlebot_0"][0]["LineStrips3D:strips"][0]
    assert len(plan) >= 2 and all(z == pytest.approx(0.03) for _, _, z in plan)
    assert any("grasped" in r["TextLog:text"][0] for r in rows["world/events"])
    axes = [r["Arrows3D:origins"] for r in rows["world/ik/target"] if r.get("Arrows3D:origins")]
    assert axes and all(len(a) == 3 for a in axes)  # the IK target's three axes while the arm moves


def gl_or_skip():
    try:
        gl_context(16, 16).free()
    except NoGLBackend as exc:
        pytest.skip(f"no OpenGL backend for offscreen rendering on this machine: {exc}")


def test_video_has_one_frame_per_k_control_periods(tmp_path):
    gl_or_skip()
    env = twin.make("warehouse-a", fidelity="physics", horizon=1)
    path = tmp_path / "episode.gif"
    video = VideoWriter(path, env, control_every=5, width=160, height=90)
    video.attach()
    run(env)
    video.close()
    frames = imageio.mimread(path)
    assert len(frames) == 1 + env.domain.team.tick_control // 5 == video.frames
    assert frames[0].shape[:2] == (90, 160)
    assert np.ptp(frames[0][..., :3]) > 50  # a rendered scene, not a blank buffer


def test_rollout_records_and_films_a_twin_episode(tmp_path, capsys):
    gl_or_skip()
    rrd, mp4 = tmp_path / "r.rrd", tmp_path / "r.mp4"
    assert main(["rollout", "warehouse-a", "--fidelity", "physics", "--policy", "scripted", "--episodes", "1",
                 "-o", "horizon=1", "--record", str(rrd), "--poses-every", "11", "--video", str(mp4),
                 "--video-every", "11"]) == 0
    out = capsys.readouterr().out
    assert "recorded 1 episode(s)" in out and "filmed 1 episode(s), 3 frames" in out
    assert imageio.get_reader(mp4).count_frames() == 3
    rows = entity_rows(rrd)
    assert len(rows["team/reward"]) == 1
    poses = rows["world/bodies/turtlebot_0\\/base_link"]
    assert [r["control_tick"] for r in poses] == [0, 11, 22]


def test_video_of_an_abstract_scenario_is_a_clear_error(tmp_path, capsys):
    assert main(["rollout", "box-pushing", "--episodes", "1", "--video", str(tmp_path / "v.mp4")]) == 2
    assert "physics twin" in capsys.readouterr().err


SHAPES = """
<mujoco>
  <asset><mesh name="tetra" vertex="0 0 0  0.1 0 0  0 0.1 0  0 0 0.1"/></asset>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.1"/>
    <geom name="post" type="box" size="0.5 0.5 0.5" pos="2 1 0.5"/>
    <body name="thing" pos="0 0 1">
      <freejoint/>
      <geom type="box" size="0.1 0.2 0.3"/>
      <geom type="sphere" size="0.05" pos="0.3 0 0"/>
      <geom type="ellipsoid" size="0.1 0.05 0.02" pos="-0.3 0 0"/>
      <geom type="capsule" size="0.04 0.2" pos="0 0.3 0" euler="90 0 0"/>
      <geom type="cylinder" size="0.03 0.1" pos="0 -0.3 0"/>
      <geom type="mesh" mesh="tetra" pos="0 0 0.4"/>
      <geom type="box" size="0.1 0.1 0.1" group="3"/>
    </body>
  </worldbody>
</mujoco>
"""


def test_every_geom_type_becomes_a_rerun_shape(tmp_path):
    import mujoco
    import rerun as rr

    from twin.viz.scene3d import ModelScene

    model = mujoco.MjModel.from_xml_string(SHAPES)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    path = tmp_path / "shapes.rrd"
    stream = rr.RecordingStream("shapes", recording_id="shapes")
    stream.save(str(path))
    ModelScene(model, data).log_geometry(stream)
    stream.flush()
    stream.disconnect()
    rows = {p: r[0] for p, r in entity_rows(path).items()}
    thing = "world/bodies/thing"
    assert rows[f"{thing}/boxes"]["Boxes3D:half_sizes"] == [pytest.approx([0.1, 0.2, 0.3])]  # group 3 not drawn
    assert rows[f"{thing}/ellipsoids"]["Ellipsoids3D:half_sizes"] == [pytest.approx([0.05] * 3),
                                                                      pytest.approx([0.1, 0.05, 0.02])]
    capsule = rows[f"{thing}/capsules"]
    assert capsule["Capsules3D:lengths"] == [pytest.approx(0.4)]
    # rerun's capsule starts at its base: the geom's centre minus half its length along its (rotated) axis
    assert capsule["Capsules3D:translations"] == [pytest.approx([0, 0.3 + 0.2, 0], abs=1e-6)]
    assert rows[f"{thing}/cylinders"]["Cylinders3D:lengths"] == [pytest.approx(0.2)]
    mesh = next(r for p, r in rows.items() if p.startswith(f"{thing}/mesh_"))
    assert len(mesh["Mesh3D:vertex_positions"]) == 4 and len(mesh["Mesh3D:triangle_indices"]) == 4
    floor = rows["world/bodies/world/planes"]["Boxes3D:half_sizes"][0]
    assert floor[:2] == pytest.approx([3.0, 2.0])  # the post's far corner (2.5, 1.5) plus the margin


def test_no_working_gl_backend_is_a_clear_error(monkeypatch):
    from twin.viz import video

    monkeypatch.setattr(video, "BACKENDS", ("no_such_backend",))
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    with pytest.raises(NoGLBackend, match="no_such_backend: .*Install Mesa's EGL"):
        gl_context(16, 16)


def test_recording_does_not_change_the_twin_episode(recorded):
    env, last, _, _, _ = recorded
    qpos, ret = env.domain.arena.data.qpos.copy(), env.engine.episode_return
    assert not env.engine.observers and not env.domain.control_listeners
    replay = run(env)  # same seed, same environment, nothing attached
    assert replay.t == last.t and env.engine.episode_return == ret
    assert np.array_equal(env.domain.arena.data.qpos, qpos)
