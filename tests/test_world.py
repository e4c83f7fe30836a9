"""The libsumo World on a real tiny town: ego placement, privileged state, bit-exact save/restore, bad input."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from pipelines.world.network import NetworkError, plan_route, read_net
from pipelines.world.route import Route, RouteError, read_routes
from pipelines.world.session import EGO_ID, World
from pipelines.world.state import ActorKind, Control, ControlKind


@pytest.fixture()
def world_and_plan(mini_town, smoke_params):
    files, static_map, net = mini_town
    route = next(r for r in read_routes(files.routes) if r.kind == "short")
    plan = plan_route(net, route)
    with World(files, smoke_params.world, seed=3, static_map=static_map) as world:
        yield world, plan


def test_plan_follows_the_route_and_finds_its_stop_lines(mini_town):
    files, _, net = mini_town
    for route in read_routes(files.routes):
        plan = plan_route(net, route)
        steps = np.hypot(*np.diff(plan.points, axis=0).T)
        assert steps.max() < 1.5, "route polyline must be continuous"
        assert abs(plan.length - route.length_m) < 0.25 * route.length_m + 30
        assert all(0 < c.s < plan.length for c in plan.controls)
    short = next(r for r in read_routes(files.routes) if r.kind == "short")
    assert plan_route(net, short).controls, "a 300+ m route in a signalised grid crosses a controlled junction"


def test_ego_moves_by_our_model_and_sumo_agrees(world_and_plan):
    world, plan = world_and_plan
    import libsumo

    s0 = world.start(plan)
    assert s0.ego.speed == 0 and 0 < s0.ego.route_s < 4.0
    assert len(s0.actors) > 0 and s0.tls_states
    for _ in range(50):
        state = world.step(Control(throttle=0.5))
    assert state.ego.speed > 3.0
    # SUMO's ego sits where our model put it (front bumper = centre + half length along the heading)
    fx, fy = libsumo.vehicle.getPosition(EGO_ID)
    cx = state.ego.x + 0.5 * state.ego.length * math.cos(state.ego.yaw)
    cy = state.ego.y + 0.5 * state.ego.length * math.sin(state.ego.yaw)
    assert math.hypot(fx - cx, fy - cy) < 0.05
    assert libsumo.vehicle.getSpeed(EGO_ID) == pytest.approx(state.ego.speed, abs=1e-6)
    assert EGO_ID not in state.actors.ids
    assert abs(state.ego.lateral) < 1.0, "driving straight from a straight lane start stays on the route"


def test_state_holds_every_kind_and_live_controls(world_and_plan):
    world, plan = world_and_plan
    state = world.start(plan)
    for _ in range(100):
        state = world.step(Control())
    kinds = set(state.actors.kind.tolist())
    assert int(ActorKind.VEHICLE) in kinds
    assert state.actors.parked.any(), "parked cars of the layout are actors"
    assert np.all(state.actors.length > 0) and np.all(state.actors.width > 0)
    for c in state.controls:
        if c.kind == ControlKind.SIGNAL:
            assert c.state == state.tls_states[c.tls_id][c.link_index]


def test_checkpoint_then_restore_replays_bit_exactly(world_and_plan, tmp_path):
    world, plan = world_and_plan
    world.start(plan)
    for _ in range(30):
        world.step(Control(throttle=0.4))
    snap = world.checkpoint(tmp_path / "state.xml")
    first = [world.step(Control(throttle=0.3, steer=0.05)) for _ in range(40)]
    world.load_state(snap)
    again = [world.step(Control(throttle=0.3, steer=0.05)) for _ in range(40)]
    for a, b in zip(first, again):
        assert a.actors.ids == b.actors.ids
        assert np.array_equal(a.actors.x, b.actors.x) and np.array_equal(a.actors.speed, b.actors.speed)
        assert a.ego == b.ego and a.tls_states == b.tls_states


def test_bad_controls_are_refused(world_and_plan):
    world, plan = world_and_plan
    world.start(plan)
    for bad in (Control(steer=float("nan")), Control(throttle=1.5), Control(brake=-0.1)):
        with pytest.raises(ValueError, match="control"):
            world.step(bad)


def test_route_with_unknown_edge_is_a_clear_error(mini_town):
    _, _, net = mini_town
    bad = Route("bad", "Mini01", "tiny", ("no_such_edge",), 10.0, (0, 0), (0, 0))
    with pytest.raises(RouteError, match="edge 'no_such_edge' is not in the network"):
        plan_route(net, bad)


def test_missing_or_corrupt_town_files_are_clear_errors(mini_town, tmp_path):
    files, _, _ = mini_town
    broken = tmp_path / "Broken"
    shutil.copytree(files.dir, broken)
    (broken / "net.net.xml").write_text("<net><edge id='a'")  # truncated XML
    with pytest.raises(NetworkError, match="net.net.xml is corrupt"):
        read_net(broken / "net.net.xml")
    (broken / "vehicles.rou.xml").unlink()
    from pipelines.world.town import TownFiles

    with pytest.raises(Exception, match="vehicles.rou.xml"):
        TownFiles(broken).validate()
