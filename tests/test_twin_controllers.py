"""Physics twin controllers (issue 4): navigation, manipulation and the warehouse macro-actions, in real physics."""

import math

import numpy as np
import pytest

from controllers.manipulation import Manipulator, Reach, top_down
from controllers.navigation import Navigator, Planner2D
from controllers.protocol import Status
from twin import arena

WAREHOUSES = ["warehouse-single", "warehouse-a", "warehouse-b", "warehouse-c", "warehouse-d", "warehouse-e"]


def waypoints(lay, i=0, starts=False):
    """The targets of TurtleBot i's macro-actions: workshops, the wait spot, its table spot (and the starts)."""
    pts = {f"W{k}": p for k, p in enumerate(lay.workshops)}
    pts["TR"] = lay.wait_spot
    pts[f"T{i}"] = lay.table_spots[i]
    if starts:
        pts.update({f"S{k}": p for k, p in enumerate(lay.starts)})
    return pts


def run(a, ctrl, hold=None, limit=5000, watch=None):
    touched = False
    while ctrl.status is Status.RUNNING and limit:
        ctrl.step()
        if hold:
            hold()
        a.sim.advance()
        limit -= 1
        if watch:
            touched = touched or watch()
    return touched


@pytest.fixture(scope="module")
def arena_a():
    return arena.build("warehouse-a")


@pytest.mark.parametrize("scenario_id", WAREHOUSES)
def test_planner_connects_every_waypoint_pair_of_every_arena(scenario_id):
    """OMPL finds a collision-free path (inflated by the robot radius) between every pair of waypoints."""
    a = arena.build(scenario_id, reset=False)
    lay = a.layout
    for i, bot in enumerate(a.turtlebots):
        planner = Planner2D(lay.map, bot.params.radius)
        pts = list(waypoints(lay, i, starts=i == 0).values())
        for p in pts:
            for q in pts:
                if p == q:
                    continue
                path = planner.plan(p, q, seed=1)
                assert path is not None, (scenario_id, i, p, q, planner.last_reason)
                assert path[0] == pytest.approx(p) and path[-1] == pytest.approx(q)
                for (x0, y0), (x1, y1) in zip(path, path[1:]):  # every segment keeps the clearance
                    n = max(2, int(math.dist((x0, y0), (x1, y1)) / 0.02))
                    for t in np.linspace(0, 1, n):
                        x, y = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
                        near_start = math.dist((x, y), p) < 0.3
                        assert lay.map.clearance(x, y) >= (0.5 if near_start else 1.0) * bot.params.radius


def test_navigation_reaches_every_waypoint_from_every_other_without_touching_a_wall(arena_a):
    a = arena_a
    a.reset()
    team = a.team()
    bot, nav = a.turtlebots[0], team.navs[0]
    obstacles = a.wall_geoms + [a.layout.table_geom]
    pts = waypoints(a.layout)
    for na, p in pts.items():
        for nb, q in pts.items():
            if na == nb:
                continue
            bot.set_pose(p[0], p[1], math.atan2(q[1] - p[1], q[0] - p[0]) + 0.8)
            a.sim.forward()
            nav.start((q[0], q[1], 0.05), 2000)
            touched = run(a, nav, team.manip.hold, watch=lambda: a.robot_contacts(bot, obstacles))
            x, y, _ = bot.pose()
            assert nav.status is Status.SUCCEEDED, (na, nb, nav.reason)
            assert math.dist((x, y), q) < 0.05 and not touched, (na, nb)


def test_a_goal_inside_an_obstacle_fails_at_once(arena_a):
    a = arena_a
    a.reset()
    nav = Navigator(a.sim, a.turtlebots[0], a.layout.map)
    cx = sum(a.layout.table_rect[::2]) / 2
    cy = sum(a.layout.table_rect[1::2]) / 2
    assert nav.start((cx, cy), 100) is Status.FAILED  # the middle of the table
    assert "inside an obstacle" in nav.reason and nav.ticks == 0
    assert nav.start((a.scenario.fields.section("map").number("room_boundary_x"), 0.5), 100) is Status.FAILED  # a wall


def test_the_waffle_pi_is_chosen_by_name_and_navigates():
    a = arena.build("warehouse-a", mobile="turtlebot3_waffle_pi")
    assert a.mobile_spec.name == "turtlebot3_waffle_pi"
    team = a.team()
    w0 = a.layout.workshops[0]
    team.start(0, 0)  # Go-W0
    while team.status(0) is Status.RUNNING:
        team.tick()
    x, y, _ = a.turtlebots[0].pose()
    assert team.status(0) is Status.SUCCEEDED and math.dist((x, y), w0) < 0.05


def test_an_unreachable_ik_target_ends_failed_and_never_hangs(arena_a):
    a = arena_a
    a.reset()
    top = a.layout.table_geom
    man = Manipulator(a.sim, a.fetch, a.arm_spec.mjcf_path,
                      [(a.data.geom_xpos[top].copy(), a.model.geom_size[top].copy())], reach=1.0)
    base, _ = a.fetch.base_pose()
    assert man.start(Reach((base[0] + 3.0, base[1], 1.0)), 200) is Status.FAILED  # far out of reach: at once
    man.start(Reach((base[0] + 0.95, base[1], 0.3), top_down(0.0)), 400)  # within the reach test, not for the arm
    run(a, man, limit=500)
    assert man.status in (Status.FAILED, Status.TIMED_OUT) and man.ticks <= 400
    assert "cannot reach" in man.reason or "did not get" in man.reason or man.status is Status.TIMED_OUT


def test_fetch_searches_each_tool_type_into_the_staging_area(arena_a):
    a = arena_a
    a.reset()
    team = a.team()
    d, lay = a.data, a.layout
    for j in range(3):
        if j == 2:  # staging holds 2: free a slot by moving a staged tool away (as a pass would)
            tool, _ = team.staged.pop(0)
            d.qpos[a.model.jnt_qposadr[tool.joint]: a.model.jnt_qposadr[tool.joint] + 3] = [0.3, 0.3, 0.05]
            a.sim.forward()
        team.start(team.fetch, 1 + team.n_bots + j)
        while team.status(team.fetch) is Status.RUNNING:
            team.tick()
        assert team.status(team.fetch) is Status.SUCCEEDED, team.reason(team.fetch)
        tool, slot = team.staged[-1]
        assert tool.type == j
        sx, sy = lay.staging_slots[slot]
        p = d.xpos[tool.body]
        assert math.hypot(p[0] - sx, p[1] - sy) < 0.03 and abs(p[2] - lay.table_z) < 0.005
    # staging full: Search-Tool idles its duration and ends failed, nothing moves
    team.start(team.fetch, 1 + team.n_bots + 0)
    while team.status(team.fetch) is Status.RUNNING:
        team.tick()
    assert team.status(team.fetch) is Status.FAILED and "full" in team.reason(team.fetch)


def test_fetch_passes_into_a_waiting_turtlebot_which_delivers_it(arena_a):
    a = arena_a
    a.reset()
    team = a.team()
    F = team.fetch
    team.start(F, 1 + team.n_bots + 2)  # Search-Tool(drill), the heaviest
    team.start(0, team.n_humans + 1)  # TurtleBot 0: Go-Tool
    while team.status(F) is Status.RUNNING or not team.go_tools[0].waiting:
        team.tick()
    assert team.status(F) is Status.SUCCEEDED
    team.start(F, 1)  # Pass-to-M0
    while team.status(F) is Status.RUNNING:
        team.tick()
    assert team.status(F) is Status.SUCCEEDED, team.reason(F)
    assert team.basket_counts(0) == [0, 0, 1] and team.staged == []
    for _ in range(3):
        team.tick()
    assert team.status(0) is Status.SUCCEEDED  # its Go-Tool ended: a tool arrived
    team.start(0, 0)  # Go-W0 with the drill in the basket
    while team.status(0) is Status.RUNNING:
        team.tick()
    x, y, _ = a.turtlebots[0].pose()
    assert team.status(0) is Status.SUCCEEDED and math.dist((x, y), a.layout.workshops[0]) < 0.05
    assert team.basket_counts(0) == [0, 0, 1]


def test_a_pass_with_no_turtlebot_present_releases_nothing(arena_a):
    a = arena_a
    a.reset()
    team = a.team()
    F = team.fetch
    team.start(F, 1 + team.n_bots + 0)
    while team.status(F) is Status.RUNNING:
        team.tick()
    tool, slot = team.staged[0]
    team.start(F, 1)  # Pass-to-M0: TurtleBot 0 is still at its start
    while team.status(F) is Status.RUNNING:
        team.tick()
        assert not a.turtlebots[0].in_basket(a.data.xpos[tool.body])
        assert a.data.xpos[tool.body][2] > a.layout.table_z - 0.01  # never dropped off the table
    assert team.status(F) is Status.FAILED and "put back" in team.reason(F)
    sx, sy = a.layout.staging_slots[slot]
    p = a.data.xpos[tool.body]
    assert math.hypot(p[0] - sx, p[1] - sy) < 0.03 and abs(p[2] - a.layout.table_z) < 0.005
    assert team.staged and team.staged[0][0] is tool


def test_the_same_macro_actions_give_the_same_trajectory():
    """Planning is seeded and everything else deterministic: two arenas run the same commands identically."""
    runs = []
    for _ in range(2):
        a = arena.build("warehouse-a")
        team = a.team(seed=7)
        team.start(0, 0)  # Go-W0: needs a planned path around the tool-room wall
        team.start(team.fetch, 1 + team.n_bots + 1)  # Search-Tool(clamp)
        for _ in range(120):
            team.tick()
        runs.append(a.data.qpos.copy())
    assert np.array_equal(runs[0], runs[1])


def test_a_physics_fault_is_raised_not_hidden(arena_a):
    from controllers.protocol import PhysicsFault

    a = arena_a
    a.reset()
    a.data.qvel[:] = np.nan
    with pytest.raises(PhysicsFault, match="physics fault"):
        a.sim.advance()
    assert a.sim.fault
    a.reset()
    assert a.sim.fault is None
    a.sim.advance()  # healthy again


def test_navigation_fails_when_the_robot_is_stuck(arena_a):
    """A map that misses the tool-room wall plans through it: the tracker notices no progress and fails."""
    from controllers.navigation import Map2D

    a = arena_a
    a.reset()
    lay = a.layout
    blind = Map2D(lay.map.width, lay.map.height, boxes=[b for b in lay.map.boxes if b[0] > 0 and b[2] < lay.map.width
                                                        and not (b[3] - b[1] > 1.0 and b[2] - b[0] < 0.2)],
                  discs=list(lay.map.discs))
    bot = a.turtlebots[0]
    nav = Navigator(a.sim, bot, blind)
    bot.set_pose(3.0, 4.0, 0.0)
    a.sim.forward()
    nav.start((4.3, 4.0), 1000)
    run(a, nav)
    assert nav.status is Status.FAILED and "stuck" in nav.reason
    assert nav.ticks * a.sim.control_dt < 10.0


def test_go_tool_waits_then_times_out_without_a_pass(arena_a):
    a = arena_a
    a.reset()
    team = a.team()
    team.start(1, team.n_humans + 1)  # TurtleBot 1: Go-Tool, nobody passes anything
    while team.status(1) is Status.RUNNING:
        team.tick()
    assert team.status(1) is Status.TIMED_OUT and team.go_tools[1].waiting
    assert team.go_tools[1].waited == team.go_tool_wait * team.tick_control
    x, y, _ = a.turtlebots[1].pose()
    assert math.dist((x, y), a.layout.table_spots[1]) < 0.05


def test_a_robot_pushed_under_the_table_edge_backs_out_and_navigates(arena_a):
    a = arena_a
    a.reset()
    lay = a.layout
    bot = a.turtlebots[0]
    x0, y0, x1, y1 = lay.table_rect
    # clear of the legs and the Fetch, and so is the straight way out (nearer the leg the robot may jam on it):
    # the base fits under the top, the map says obstacle
    start = (x0 + 0.1, y1 - 0.3)
    bot.set_pose(*start, 0.0)
    a.sim.forward()
    nav = Navigator(a.sim, bot, lay.map, seed=3)
    nav.start((*lay.wait_spot, 0.05), 2000)
    assert nav.status is Status.RUNNING, nav.reason
    assert not nav.planner.valid(*start)
    assert nav.path[0] == pytest.approx(start, abs=1e-6) and nav.planner.valid(*nav.path[1])
    run(a, nav)
    assert nav.status is Status.SUCCEEDED, nav.reason
    assert math.dist(bot.pose()[:2], lay.wait_spot) < 0.1


@pytest.mark.parametrize("seed", range(8))
def test_a_turtlebot_driving_to_the_table_keeps_clear_of_the_other_hand_over_spot(seed):
    """warehouse-single's hand-over spots lie 0.48 m apart, and both TurtleBots set off for them at once: the
    one that arrives second used to plan around the other's spot while it was still empty, push the robot
    waiting there off it and block both spots (6 of these 8 planner seeds pushed it 10-30 cm)."""
    a = arena.build("warehouse-single")
    lay, bots = a.layout, a.turtlebots
    bots[0].set_pose(3.0, 1.5, math.pi)
    bots[1].set_pose(3.0, 2.5, math.pi)
    a.sim.forward()
    team = a.team(seed=seed)
    go_tool = team.n_humans + 1
    team.start(0, go_tool)
    team.start(1, go_tool)  # nearer its spot: it arrives first
    pushed = 0.0
    while not team.go_tools[0].waiting and team.status(0) is Status.RUNNING:
        team.tick()
        if team.go_tools[1].waiting:
            pushed = max(pushed, math.dist(bots[1].pose()[:2], lay.table_spots[1]))
    assert team.go_tools[0].waiting, team.reason(0)
    assert math.dist(bots[0].pose()[:2], lay.table_spots[0]) < 0.05
    assert pushed < 0.03


def test_navigation_plans_around_a_robot_that_stopped_on_its_path(arena_a):
    a = arena_a
    a.reset()
    lay, bot = a.layout, a.turtlebots[0]
    bot.set_pose(*lay.wait_spot, 0.0)
    a.sim.forward()
    nav = Navigator(a.sim, bot, lay.map, seed=1)
    nav.start((*lay.workshops[0], 0.05), 2000)
    (x0, y0), (x1, y1) = nav.path[-2:]
    blocker = (x0 + 0.6 * (x1 - x0), y0 + 0.6 * (y1 - y0), 0.18)  # on the last segment
    aside = (blocker[0], blocker[1] + 2.0, 0.18)
    assert not nav.replan_around([aside])
    old = list(nav.path)
    assert nav.replan_around([blocker])
    assert nav.path != old and nav.status is Status.RUNNING
    need = bot.params.radius + nav.planner.margin + blocker[2]
    for (ax, ay), (bx, by) in zip(nav.path, nav.path[1:]):
        for t in np.linspace(0.0, 1.0, 50):
            assert math.dist((ax + t * (bx - ax), ay + t * (by - ay)), blocker[:2]) >= need - 0.03
    assert not nav.replan_around([blocker])  # once per place a robot stands
    nav.cancel()


@pytest.mark.parametrize("seed", range(4))
def test_two_turtlebots_driving_at_each_other_pass_without_touching(seed):
    """One drives from the wait spot to workshop 0 while the other drives back along the same line: one stands
    for the other (the higher index), which plans around it.  Without giving way planner seed 1 left both stuck
    against each other and seed 2 had them touch."""
    a = arena.build("warehouse-a")
    lay, bots = a.layout, a.turtlebots
    (wx, wy), (hx, hy) = lay.wait_spot, lay.workshops[0]
    bots[0].set_pose(wx, wy, math.atan2(hy - wy, hx - wx))
    bots[1].set_pose(hx, hy, math.atan2(wy - hy, wx - hx))
    a.sim.forward()
    team = a.team(seed=seed)
    team.start(0, 0)              # Go-W0
    team.start(1, team.n_humans)  # Go-TR
    m, d = a.model, a.data
    trees = {int(m.body_treeid[bot.root]) for bot in bots}
    gave_way = touching = 0
    for _ in range(400):
        if team.status(0) is not Status.RUNNING and team.status(1) is not Status.RUNNING:
            break
        team.tick()
        gave_way += team.navs[1].giving_way
        touching += any({int(m.body_treeid[m.geom_bodyid[g1]]), int(m.body_treeid[m.geom_bodyid[g2]])} == trees
                        for g1, g2 in zip(d.contact.geom1[:d.ncon], d.contact.geom2[:d.ncon]))
    assert team.status(0) is Status.SUCCEEDED and team.status(1) is Status.SUCCEEDED, (team.reason(0), team.reason(1))
    assert gave_way > 0 and touching == 0
