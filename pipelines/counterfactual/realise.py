"""Realise counterfactuals in the SUMO world: edit, step once, read back, relabel with the expert, restore.

At an anchor frame the caller has the factual state, the expert's factual action and
memory, bundled with the world and the route as an :class:`AnchorFrame`. For every CF
:func:`realise_at_anchor` makes a detour from the factual frame — by default in a forked copy of
the process (the factual simulation is never edited;
measured: SUMO 1.28 segfaulted in the factual step after ~90 move +
``loadState`` detours on a Town01 route; a plainer repro with 225 detours did not), or with ``mode="reload"`` by checkpointing the
world (``World.checkpoint``: save and reload, so the factual branch too continues from a
loaded state and the replay is bit-exact) and restoring it after each detour.
A detour applies its edits through libsumo, advances two steps
(SUMO reports a person moved by ``moveToXY`` with its jump as speed for one step)
with the expert's *factual* control (the ego moves exactly as in the factual run),
reads the edited WorldState, lets the expert relabel it and measures how well the edit
realised the CF. An edit SUMO refuses, or a target
position off the network, is recorded on that CF as the reason; the run goes on and
the factual world is restored either way.

Realisation error (metres): for every moved / inserted actor, the distance between
where it is after the detour and where the CF put it advanced by its speed for
the detour's steps; a removed actor still present or a signal not showing the CF state counts as
``inf``.

Validity. The detour's steps move the world too, so the expert's decision on the edited
world can change for reasons the edit cannot explain (a pedestrian moved away from the
road, and the decision still turns from SLOW to STOP because a car cut in meanwhile).
At every anchor :func:`realise_at_anchor` therefore also realises the *null edit* (the
same detour with nothing changed) and records the expert's class on it (``null_class``).
``reaches_target`` is the paper's criterion (the expert's class on the edited world is the
target class); a CF is ``valid`` only when it also differs from the null edit's class
(:func:`edit_caused`) and its realisation error is within ``max_error_m``
(``counterfactual.max_realisation_error``: an edit SUMO put elsewhere is not the CF the student
was asked about). A null edit that could not be realised leaves every CF of the
anchor not valid: the change cannot be attributed.
"""

from __future__ import annotations

import math
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pipelines.counterfactual.edits import (
    Edit, EditPlanError, InsertActor, MoveActor, RemoveActor, SetSignal, edit_kind, plan_edits,
)
from pipelines.observe.observe import observe
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import PEDESTRIAN, TWO_WHEELER
from pipelines.world.state import WorldState, sumo_angle_from_yaw

if TYPE_CHECKING:
    from pipelines.expert import Expert
    from pipelines.expert.decision import ExpertMemory
    from pipelines.world.route import RoutePlan
    from pipelines.world.session import World

NETWORK_TOLERANCE_M = {"passenger": 4.0, "bicycle": 4.0, "pedestrian": 4.0}
DETOUR_STEPS = 2
NO_TARGET = -1  # the target of a null edit or a random edit: none (reaches_target is then always false)


@dataclass(frozen=True)
class AnchorFrame:
    """What every realisation at one anchor frame starts from: the live world there, the route, the expert with
    its memory before the frame, the factual state, the expert's factual control (a detour drives the ego with
    it) and whether the observation counts the stop as served; ``obs`` observes the edited world as the anchor
    was observed."""

    world: World
    plan: RoutePlan
    expert: Expert
    memory: ExpertMemory | None
    factual: WorldState
    factual_control: object
    stop_served: bool
    obs: ObserveParams


class EditRefused(RuntimeError):
    """SUMO refused an edit, or its target is off the network."""


@dataclass
class Realisation:
    """One CF written into the world: whether SUMO took it, the expert's relabel, validity and the edited state."""

    status: str  # realised | refused | not_planned
    reason: str = ""
    edits: list[Edit] = field(default_factory=list)
    edit_kind: str = "none"
    expert_class: int = -1
    expert_hazard: str = ""
    reaches_target: bool = False  # the paper's validity: the expert's class on the edited world is the target
    null_class: int = -1  # the expert's class on the null edit of the same anchor (-1: not realised)
    valid: bool = False  # reaches_target and the edit caused it (edit_caused)
    realisation_error_m: float = math.inf
    observation: np.ndarray | None = None  # filtered observation of the edited world
    slot_ids: tuple[str, ...] = ()
    edited_state: WorldState | None = None
    expert_action: object | None = None


def _ls():
    from pipelines.world.sumo_import import libsumo

    return libsumo()


def _vclass(slot_type: int) -> str:
    return {PEDESTRIAN: "pedestrian", TWO_WHEELER: "bicycle"}.get(slot_type, "passenger")


def _on_network(x: float, y: float, vclass: str) -> tuple[str, float, int]:
    """Nearest lane of ``vclass`` to (x, y); refuses when it is farther than the tolerance."""
    ls = _ls()
    try:
        edge, pos, lane = ls.simulation.convertRoad(x, y, False, vclass)
    except Exception as e:
        raise EditRefused(f"({x:.1f}, {y:.1f}) is outside the network: no {vclass} lane found ({e})") from e
    if not edge:
        raise EditRefused(f"({x:.1f}, {y:.1f}) is outside the network: no {vclass} lane found")
    px, py = ls.simulation.convert2D(edge, pos, lane)
    d = math.hypot(px - x, py - y)
    if d > NETWORK_TOLERANCE_M[vclass]:
        raise EditRefused(f"({x:.1f}, {y:.1f}) is outside the network: nearest {vclass} lane {edge}_{lane} is {d:.1f} m away")
    return edge, pos, lane


def _front(x: float, y: float, yaw: float, length: float) -> tuple[float, float]:
    # SUMO positions vehicles and persons by their front; our states hold box centres
    return x + 0.5 * length * math.cos(yaw), y + 0.5 * length * math.sin(yaw)


def apply_edit(e: Edit, factual: WorldState, tls_programs: dict[str, str], force_insert: bool = True) -> None:
    """Apply one edit through libsumo (raises EditRefused with SUMO's reason). ``force_insert``: place an
    inserted vehicle with ``moveTo`` at once (in a throw-away fork only; in reload mode SUMO inserts it
    when its insertion checks allow)."""
    ls = _ls()
    try:
        if isinstance(e, SetSignal):
            if e.tls_id not in factual.tls_states:
                raise EditRefused(f"signal {e.tls_id!r} does not exist")
            cur = ls.trafficlight.getRedYellowGreenState(e.tls_id)
            if not 0 <= e.link_index < len(cur):
                raise EditRefused(f"signal {e.tls_id!r} has no link {e.link_index}")
            tls_programs.setdefault(e.tls_id, ls.trafficlight.getProgram(e.tls_id))
            ls.trafficlight.setRedYellowGreenState(e.tls_id, cur[:e.link_index] + e.state + cur[e.link_index + 1:])
        elif isinstance(e, RemoveActor):
            if e.slot_type == PEDESTRIAN:
                ls.person.remove(e.actor_id)
            else:
                ls.vehicle.remove(e.actor_id)
        elif isinstance(e, MoveActor):
            i = factual.actors.index(e.actor_id)
            length = float(factual.actors.length[i])
            _on_network(e.x, e.y, _vclass(e.slot_type))
            fx, fy = _front(e.x, e.y, e.yaw, length)
            if e.slot_type == PEDESTRIAN:
                ls.person.moveToXY(e.actor_id, "", fx, fy, sumo_angle_from_yaw(e.yaw), keepRoute=2)
                ls.person.setSpeed(e.actor_id, max(e.speed, 0.01))
            else:
                ls.vehicle.moveToXY(e.actor_id, "", -1, fx, fy, sumo_angle_from_yaw(e.yaw), keepRoute=2)
                ls.vehicle.setSpeedMode(e.actor_id, 0)  # the CF speed at once, not after braking (loadState resets it)
                ls.vehicle.setSpeed(e.actor_id, e.speed)
        elif isinstance(e, InsertActor):
            vclass = _vclass(e.slot_type)
            edge, pos, lane = _on_network(e.x, e.y, vclass)
            if edge.startswith(":"):
                raise EditRefused(f"({e.x:.1f}, {e.y:.1f}) is inside a junction: SUMO cannot insert there")
            if e.slot_type == PEDESTRIAN:
                ls.person.add(e.actor_id, edge, pos, depart=-3, typeID="DEFAULT_PEDTYPE")  # -3: now
                ls.person.appendWalkingStage(e.actor_id, [edge], ls.lane.getLength(f"{edge}_{lane}"))
                ls.person.setSpeed(e.actor_id, max(e.speed, 0.01))
            else:
                rid = f"{e.actor_id}_route"
                ls.route.add(rid, [edge])
                vtype = "DEFAULT_BIKETYPE" if e.slot_type == TWO_WHEELER else "DEFAULT_VEHTYPE"
                # SUMO's lane position is the front bumper: the CF position is the box centre
                pos = min(pos + 0.5 * ls.vehicletype.getLength(vtype), ls.lane.getLength(f"{edge}_{lane}") - 0.5)
                ls.vehicle.add(e.actor_id, rid, typeID=vtype, depart="now", departLane=str(lane), departPos=str(pos),
                               departSpeed=str(e.speed))
                if force_insert:
                    ls.vehicle.moveTo(e.actor_id, f"{edge}_{lane}", pos)
                ls.vehicle.setSpeedMode(e.actor_id, 0)
                ls.vehicle.setSpeed(e.actor_id, e.speed)
        else:
            raise EditRefused(f"unknown edit {e!r}")
    except EditRefused:
        raise
    except Exception as ex:  # libsumo raises TraCIException (and others) with SUMO's message
        raise EditRefused(f"SUMO refused {e.kind} of {getattr(e, 'actor_id', getattr(e, 'tls_id', '?'))}: {ex}") from ex


def realisation_error(edits: list[Edit], edited: WorldState, dt: float, steps: int = 1) -> float:
    """Worst metres between where each edited actor is and where the CF put it (see module docstring)."""
    worst = 0.0
    a = edited.actors
    for e in edits:
        if isinstance(e, SetSignal):
            st = edited.tls_states.get(e.tls_id, "")
            if not (0 <= e.link_index < len(st)) or st[e.link_index] != e.state:
                return math.inf
        elif isinstance(e, RemoveActor):
            if e.actor_id in a.ids:
                return math.inf
        else:
            if e.actor_id not in a.ids:
                return math.inf
            i = a.index(e.actor_id)
            ex = e.x + e.speed * dt * steps * math.cos(float(a.yaw[i]))
            ey = e.y + e.speed * dt * steps * math.sin(float(a.yaw[i]))
            worst = max(worst, math.hypot(float(a.x[i]) - ex, float(a.y[i]) - ey))
    return worst


def _detour(anchor: AnchorFrame, edits: list[Edit], target: int, force_insert: bool = True,
            programs: dict[str, str] | None = None) -> Realisation:
    """Apply ``edits``, advance, read and relabel (the caller restores the world, or throws this process away).

    ``programs`` (tls id -> program id) receives the program of every signal an edit switched, for the caller to put back.
    """
    programs = {} if programs is None else programs
    world = anchor.world
    rec = Realisation("refused", edits=edits, edit_kind=edit_kind(edits))
    try:
        for e in edits:
            apply_edit(e, anchor.factual, programs, force_insert)
        if force_insert and any(isinstance(e, InsertActor) for e in edits):
            world.resync_actors()  # a vehicle placed at once departs without SUMO reporting it
        # two steps: SUMO reports a moved person's jump as its speed for one step
        for _ in range(DETOUR_STEPS):
            world.advance(anchor.factual_control)
        edited = world.state()
        action, _ = anchor.expert.act(edited, anchor.plan, anchor.memory)
        o = observe(edited, anchor.plan, anchor.obs, anchor.stop_served)
        rec.status = "realised"
        rec.expert_class = int(action.action_class)
        rec.expert_hazard = action.hazard.name.lower()
        rec.reaches_target = rec.expert_class == int(target)
        rec.realisation_error_m = realisation_error(edits, edited, world.params.step_length, DETOUR_STEPS)
        rec.observation, rec.slot_ids = o.features.astype(np.float64), o.slot_ids
        rec.edited_state, rec.expert_action = edited, action
    except EditRefused as e:
        rec.reason = str(e)
    except Exception as e:  # a SUMO failure during the detour: recorded, the factual run is restored
        rec.reason = f"detour failed: {type(e).__name__}: {e}"
    return rec


def _in_forked_child(fn, timeout_s: float) -> Realisation | str:
    """Run ``fn`` in a fork of this process (its own copy of the SUMO simulation); the parent's world is
    never touched. Returns the child's Realisation, or a reason string when the child crashed."""
    import os
    import pickle
    import select
    import signal

    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # child: never returns
        code = 0
        try:
            rec = fn()
            data = pickle.dumps(rec, protocol=pickle.HIGHEST_PROTOCOL)
        except BaseException as e:  # noqa: BLE001
            data, code = pickle.dumps(f"detour failed: {type(e).__name__}: {e}"), 1
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(w, view):]
        finally:
            os._exit(code)
    os.close(w)
    chunks, deadline = [], time.monotonic() + timeout_s
    try:
        while True:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([r], [], [], left)[0]:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                return f"detour took longer than {timeout_s:g} s: killed"
            chunk = os.read(r, 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
    finally:
        os.close(r)
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        return f"SUMO crashed during the detour (signal {os.WTERMSIG(status)}); the factual run is unaffected"
    try:
        return pickle.loads(b"".join(chunks))
    except Exception as e:
        return f"detour result unreadable: {type(e).__name__}: {e}"


def edit_caused(expert_class: int, null_class: int) -> bool:
    """Whether the expert's decision on the edited world differs from its decision on the (realised) null edit."""
    return null_class >= 0 and expert_class >= 0 and expert_class != null_class


def realise_at_anchor(anchor: AnchorFrame, items: list[tuple[np.ndarray, np.ndarray, tuple[str, ...], int]],
                      id_prefix: str, *, state_dir: Path | None = None, mode: str = "fork",
                      timeout_s: float = 30.0, null_class: int | None = None,
                      max_error_m: float = math.inf) -> list[Realisation]:
    """Realise every ``(query_row, cf_row, slot_ids, target_class)`` of one anchor frame, each attributed
    against the null edit (module docstring): realised here first, unless the caller gives its class
    ``null_class`` from an earlier batch at the same anchor. A realisation farther than ``max_error_m``
    from its CF (:func:`realisation_error`) is not ``valid``.

    ``mode="fork"`` (default) runs each detour in a forked copy of this process, so the
    factual simulation is never edited at all and a SUMO crash in a detour costs only
    that CF; ``mode="reload"`` edits this simulation and restores it with
    ``World.checkpoint`` / ``load_state`` (the recipe in docs/design.md, section
    'Bit-exact replay with saveState and loadState'). In both modes the
    caller then advances the factual run as usual."""
    planned: list[tuple[list[Edit] | str, int]] = []
    for j, (qrow, cfrow, slot_ids, target) in enumerate(items):
        try:
            planned.append((plan_edits(qrow, cfrow, slot_ids, anchor.factual.ego, anchor.obs,
                                       new_id_prefix=f"{id_prefix}_{j}"), target))
        except EditPlanError as e:
            planned.append((str(e), target))
    if not planned:
        return []
    if null_class is None:
        planned.insert(0, ([], NO_TARGET))  # the null edit: the same detour, nothing changed
    out = _realise_planned(anchor, planned, state_dir, mode, timeout_s)
    if null_class is None:
        null = out.pop(0)
        null_class = null.expert_class if null.status == "realised" else -1
    for rec in out:
        rec.null_class = null_class
        rec.valid = (rec.reaches_target and edit_caused(rec.expert_class, null_class)
                     and rec.realisation_error_m <= max_error_m)
    return out


def _realise_planned(anchor: AnchorFrame, planned: list[tuple[list[Edit] | str, int]], state_dir: Path | None,
                     mode: str, timeout_s: float) -> list[Realisation]:
    """One detour per planned edit list (a string: the reason it could not be planned), in forks or with reloads."""
    out: list[Realisation] = []
    if mode == "fork":
        for edits, target in planned:
            if isinstance(edits, str):
                out.append(Realisation("not_planned", edits))
                continue
            got = _in_forked_child(lambda: _detour(anchor, edits, target), timeout_s)
            out.append(got if isinstance(got, Realisation)
                       else Realisation("refused", got, edits=edits, edit_kind=edit_kind(edits)))
        return out
    if mode != "reload":
        raise ValueError(f"realisation mode {mode!r} is not 'fork' or 'reload'")
    world = anchor.world
    with tempfile.TemporaryDirectory(dir=state_dir) as tmp:
        snap = world.checkpoint(Path(tmp) / "anchor.xml")
        for edits, target in planned:
            if isinstance(edits, str):
                out.append(Realisation("not_planned", edits))
                continue
            programs: dict[str, str] = {}
            try:
                rec = _detour(anchor, edits, target, force_insert=False, programs=programs)
            finally:
                try:
                    _restore_programs(programs)
                finally:
                    world.load_state(snap)
            out.append(rec)
    return out


def _restore_programs(programs: dict[str, str]) -> None:
    """Put back the signal programs a detour switched (tls id -> program id); a signal SUMO will not restore is an
    error, since the factual run would go on with the edited signal."""
    ls = _ls()
    failed = []
    for tls, prog in programs.items():
        try:
            ls.trafficlight.setProgram(tls, prog)
        except Exception as e:  # libsumo's TraCIException
            failed.append(f"{tls} -> program {prog!r}: {e}")
    if failed:
        raise RuntimeError(f"could not restore the signal program(s) of the factual run: {'; '.join(failed)}")
