"""Scene geometry shared by the renderers: the town's static mesh and the per-frame dynamic boxes.

Everything the camera draws is a list of flat-coloured triangles (world coordinates,
metres, z up from the ground) with a semantic class per triangle; the LiDAR casts rays
against the same content in analytic form (oriented boxes, building walls and roofs,
the ground plane), which is exact and much faster than ray-triangle tests.

The static part of a town is built once per :class:`StaticMap` and cut into square
tiles, so a frame only touches the tiles within the sensor's range. The mesh type and the
triangle primitives are in :mod:`~pipelines.sensors.mesh`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from pipelines.sensors.mesh import (
    Mesh, box_mesh, box_triangles, dashed, dedupe, flat_mesh, offset_line, strip_triangles, triangulate_polygon,
    wall_triangles,
)
from pipelines.world.state import ActorKind, Actors, WorldState
from pipelines.world.static_map import StaticMap


class Sem(IntEnum):
    """Semantic classes of the camera's semantic image and of LiDAR points."""

    NONE = 0  # sky / no hit
    TERRAIN = 1
    ROAD = 2
    LANE_MARKING = 3
    SIDEWALK = 4
    BUILDING = 5
    POLE = 6
    TRAFFIC_LIGHT = 7
    VEHICLE = 8
    MOTORCYCLE = 9
    BICYCLE = 10
    PEDESTRIAN = 11


SEM_OF_KIND = {ActorKind.VEHICLE: Sem.VEHICLE, ActorKind.MOTORCYCLE: Sem.MOTORCYCLE,
               ActorKind.BICYCLE: Sem.BICYCLE, ActorKind.PEDESTRIAN: Sem.PEDESTRIAN}

# RGB colours (before shading). Actors are coloured by kind so the learner can tell kinds apart.
SKY_RGB = (135, 175, 215)
COLOUR = {
    "terrain": (86, 110, 62), "road": (68, 68, 72), "marking": (225, 225, 225), "centre_line": (220, 180, 40),
    "sidewalk": (150, 148, 140), "kerb": (185, 183, 175), "crossing": (230, 230, 230), "pole": (120, 120, 125),
    "housing": (35, 35, 35), "lamp_off": (55, 55, 55),
}
KIND_RGB = {ActorKind.VEHICLE: (40, 80, 175), ActorKind.MOTORCYCLE: (160, 50, 160),
            ActorKind.BICYCLE: (30, 165, 165), ActorKind.PEDESTRIAN: (225, 120, 40)}
LAMP_RGB = {"red": (255, 0, 0), "yellow": (255, 200, 0), "green": (0, 230, 0)}
BUILDING_RGB = np.array([(170, 150, 125), (140, 130, 120), (185, 175, 160), (120, 105, 95), (160, 160, 168)])
# Semantic palette for pictures of the semantic image (CityScapes-like).
SEM_PALETTE = np.array([
    (70, 130, 180), (152, 251, 152), (128, 64, 128), (157, 234, 50), (244, 35, 232), (70, 70, 70),
    (153, 153, 153), (250, 170, 30), (0, 0, 142), (0, 0, 230), (119, 11, 32), (220, 20, 60)], np.uint8)

SIDEWALK_HEIGHT = 0.15
MARKING_WIDTH = 0.15
MARKING_Z = 0.02
GROUND_Z = -0.03
TILE_M = 64.0

# Signal head geometry: housing from SIGNAL_HEAD_HEIGHT up, three lamps red/yellow/green top to bottom.
HOUSING_DEPTH, HOUSING_WIDTH, HOUSING_HEIGHT = 0.35, 0.45, 1.05
LAMP_SIZE, LAMP_DEPTH = 0.32, 0.06
LAMP_OFFSETS = {"red": 0.87, "yellow": 0.525, "green": 0.18}  # lamp centre above the housing bottom


def lamp_of_state(ch: str) -> str | None:
    """SUMO link state -> which lamp is lit (None = dark)."""
    if ch in ("r", "u"):
        return "red"
    if ch in ("y", "Y"):
        return "yellow"
    if ch in ("g", "G", "s"):
        return "green"
    return None


# ---------------------------------------------------------------------- static mesh
@dataclass
class TiledMesh:
    """The static mesh, triangles sorted by square tile; ``select`` picks the tiles near a point."""

    mesh: Mesh
    tile_xy: np.ndarray  # (T, 2) tile centres
    starts: np.ndarray  # (T,) first triangle of each tile
    counts: np.ndarray  # (T,)

    @classmethod
    def build(cls, mesh: Mesh, tile: float = TILE_M) -> TiledMesh:
        if len(mesh) == 0:
            return cls(mesh, np.zeros((0, 2)), np.zeros(0, np.int64), np.zeros(0, np.int64))
        cen = mesh.tris[:, :, :2].mean(1)
        ij = np.floor(cen / tile).astype(np.int64)
        key = (ij[:, 0] + (1 << 20)) * (1 << 21) + (ij[:, 1] + (1 << 20))
        order = np.argsort(key, kind="stable")
        key = key[order]
        sorted_mesh = Mesh(mesh.tris[order], mesh.rgb[order], mesh.sem[order])
        uniq, starts, counts = np.unique(key, return_index=True, return_counts=True)
        ti = uniq // (1 << 21) - (1 << 20)
        tj = uniq % (1 << 21) - (1 << 20)
        tile_xy = np.stack([(ti + 0.5) * tile, (tj + 0.5) * tile], 1)
        return cls(sorted_mesh, tile_xy, starts, counts)

    def ranges_near(self, x: float, y: float, radius: float) -> list[tuple[int, int]]:
        """(first, count) runs of triangles in tiles within ``radius`` of (x, y), merged where contiguous."""
        if len(self.starts) == 0:
            return []
        d = np.hypot(self.tile_xy[:, 0] - x, self.tile_xy[:, 1] - y)
        sel = np.flatnonzero(d <= radius + TILE_M * 0.7072)
        runs: list[tuple[int, int]] = []
        for t in sel:
            s, c = int(self.starts[t]), int(self.counts[t])
            if runs and runs[-1][0] + runs[-1][1] == s:
                runs[-1] = (runs[-1][0], runs[-1][1] + c)
            else:
                runs.append((s, c))
        return runs

    def select(self, x: float, y: float, radius: float) -> Mesh:
        runs = self.ranges_near(x, y, radius)
        if not runs:
            return Mesh.empty()
        idx = np.concatenate([np.arange(s, s + c) for s, c in runs])
        return Mesh(self.mesh.tris[idx], self.mesh.rgb[idx], self.mesh.sem[idx])


def spread_signal_heads(static_map: StaticMap) -> np.ndarray:
    """(H, 4) x, y, z, yaw of each signal head; heads of one stop line sharing a spot are put side by side."""
    heads = static_map.signal_heads
    if not heads:
        return np.zeros((0, 4))
    out = np.array([[h.x, h.y, h.z, h.yaw] for h in heads], np.float64)
    seen: dict[tuple[int, int], int] = {}
    for i, h in enumerate(heads):
        key = (round(h.x * 2), round(h.y * 2))
        k = seen.get(key, 0)
        seen[key] = k + 1
        if k:
            # the head faces the traffic (yaw); its right as seen by the driver is the head's left: move outwards
            out[i, 0] += -math.sin(h.yaw) * 0.5 * k
            out[i, 1] += math.cos(h.yaw) * 0.5 * k
    return out


def static_boxes(static_map: StaticMap) -> np.ndarray:
    """Static obstacles as oriented boxes (K, 8): cx, cy, yaw, length, width, z0, z1, sem. Poles and signal heads."""
    rows = []
    for x, y, r, h in static_map.poles:
        side = max(2 * r, 0.2)
        rows.append([x, y, 0.0, side, side, 0.0, h, Sem.POLE])
    for x, y, z, yaw in spread_signal_heads(static_map):
        rows.append([x, y, yaw, 0.2, 0.2, 0.0, z, Sem.POLE])
        rows.append([x, y, yaw, HOUSING_DEPTH, HOUSING_WIDTH, z, z + HOUSING_HEIGHT, Sem.TRAFFIC_LIGHT])
    return np.array(rows, np.float64).reshape(-1, 8)


def build_static_mesh(static_map: StaticMap) -> Mesh:
    """The town's static geometry (ground, roads, buildings, poles, parked cars) as one mesh."""
    parts: list[Mesh] = []
    xmin, ymin, xmax, ymax = static_map.bounds
    # ground: tiled so culling works and no triangle is huge
    m = 100.0
    xs = np.arange(xmin - m, xmax + m + TILE_M, TILE_M)
    ys = np.arange(ymin - m, ymax + m + TILE_M, TILE_M)
    g = []
    for x0, x1 in zip(xs[:-1], xs[1:]):
        for y0, y1 in zip(ys[:-1], ys[1:]):
            a, b, c, d = (x0, y0, GROUND_Z), (x1, y0, GROUND_Z), (x1, y1, GROUND_Z), (x0, y1, GROUND_Z)
            g += [[a, b, c], [a, c, d]]
    parts.append(flat_mesh(g, COLOUR["terrain"], Sem.TERRAIN))

    by_edge: dict[str, list] = {}
    road, sidewalk, marking, centre, crossing = [], [], [], [], []
    kerb = []
    for ln in static_map.lanes:
        if len(ln.shape) < 2 and ln.kind != "walkingarea":
            continue
        if ln.kind in ("road", "internal"):
            road.append(strip_triangles(ln.shape, ln.width / 2, -ln.width / 2, 0.0))
            if ln.kind == "road":
                by_edge.setdefault(ln.edge, []).append(ln)
        elif ln.kind == "sidewalk":
            sidewalk.append(strip_triangles(ln.shape, ln.width / 2, -ln.width / 2, SIDEWALK_HEIGHT))
            for off in (ln.width / 2, -ln.width / 2):
                kerb.append(wall_triangles(offset_line(ln.shape, off), 0.0, SIDEWALK_HEIGHT))
        elif ln.kind == "walkingarea":
            sidewalk.append(triangulate_polygon(ln.shape, SIDEWALK_HEIGHT))
        elif ln.kind == "crossing":
            for dash in dashed(ln.shape, on=0.5, off=0.5):
                crossing.append(strip_triangles(dash, ln.width / 2 - 0.2, -ln.width / 2 + 0.2, MARKING_Z))
    for junction_poly in static_map.junctions.values():
        road.append(triangulate_polygon(junction_poly, 0.0))
    for lanes in by_edge.values():
        lanes = sorted(lanes, key=lambda ln: int(ln.id.rsplit("_", 1)[1]) if ln.id.rsplit("_", 1)[-1].isdigit() else 0)
        for k, ln in enumerate(lanes):
            if k == 0:  # outer edge line
                marking.append(strip_triangles(offset_line(ln.shape, -ln.width / 2 + 0.25), MARKING_WIDTH / 2, -MARKING_WIDTH / 2, MARKING_Z))
            if k == len(lanes) - 1:  # the centre line towards the opposite direction
                centre.append(strip_triangles(offset_line(ln.shape, ln.width / 2 - 0.1), MARKING_WIDTH / 2, -MARKING_WIDTH / 2, MARKING_Z))
            else:
                for dash in dashed(offset_line(ln.shape, ln.width / 2)):
                    marking.append(strip_triangles(dash, MARKING_WIDTH / 2, -MARKING_WIDTH / 2, MARKING_Z))

    def cat(lst):
        return np.concatenate(lst) if lst else np.zeros((0, 3, 3))

    parts.append(flat_mesh(cat(road), COLOUR["road"], Sem.ROAD, shaded=False))
    parts.append(flat_mesh(cat(sidewalk), COLOUR["sidewalk"], Sem.SIDEWALK, shaded=False))
    parts.append(flat_mesh(cat(kerb), COLOUR["kerb"], Sem.SIDEWALK))
    parts.append(flat_mesh(cat(marking), COLOUR["marking"], Sem.LANE_MARKING, shaded=False))
    parts.append(flat_mesh(cat(centre), COLOUR["centre_line"], Sem.LANE_MARKING, shaded=False))
    parts.append(flat_mesh(cat(crossing), COLOUR["crossing"], Sem.LANE_MARKING, shaded=False))
    for i, (poly, h) in enumerate(zip(static_map.buildings, static_map.building_heights)):
        ring = dedupe(np.asarray(poly, np.float64))
        if len(ring) < 3:
            continue
        if np.linalg.norm(ring[0] - ring[-1]) > 1e-6:
            ring = np.vstack([ring, ring[:1]])
        tris = np.concatenate([wall_triangles(ring, 0.0, float(h)), triangulate_polygon(ring, float(h))])
        parts.append(flat_mesh(tris, BUILDING_RGB[i % len(BUILDING_RGB)], Sem.BUILDING))
    sb = static_boxes(static_map)
    if len(sb):
        rgb = np.where((sb[:, 7] == Sem.TRAFFIC_LIGHT)[:, None], COLOUR["housing"], COLOUR["pole"])
        parts.append(box_mesh(sb[:, 0], sb[:, 1], sb[:, 2], sb[:, 3], sb[:, 4], sb[:, 5], sb[:, 6], rgb, sb[:, 7].astype(np.uint8)))
    return Mesh.concat(parts)


# ---------------------------------------------------------------------- per frame
_last_scene_actors: tuple = (None, None, None)  # (actors, static_map, result): every sensor of a frame asks once


def scene_actors(state: WorldState, static_map: StaticMap) -> Actors:
    """The state's actors plus the map's parked cars that the state does not already hold (matched by id)."""
    global _last_scene_actors
    actors, sm, result = _last_scene_actors
    if actors is state.actors and sm is static_map:  # held references: identity cannot be reused
        return result
    parked = static_map.parked_actors()
    if len(parked) == 0:
        result = state.actors
    else:
        have = set(state.actors.ids)
        missing = np.fromiter((i not in have for i in parked.ids), bool, len(parked))
        result = state.actors.concat(parked.select(missing)) if missing.any() else state.actors
    _last_scene_actors = (state.actors, static_map, result)
    return result


def actor_rgb(kind: np.ndarray) -> np.ndarray:
    """The RGB colour of each actor kind."""
    table = np.array([KIND_RGB[ActorKind(k)] for k in range(len(ActorKind))], np.float64)
    return table[kind.astype(np.int64)]


def actor_sem(kind: np.ndarray) -> np.ndarray:
    """The semantic class of each actor kind."""
    table = np.array([SEM_OF_KIND[ActorKind(k)] for k in range(len(ActorKind))], np.uint8)
    return table[kind.astype(np.int64)]


def lamp_boxes(state: WorldState, static_map: StaticMap, heads_xyzyaw: np.ndarray, near_xy, radius: float) -> np.ndarray:
    """Lit lamps of the signal heads within ``radius``: (L, 10) cx, cy, yaw, l, w, z0, z1, r, g, b."""
    return _lamps_near(state, static_map, heads_xyzyaw, near_xy, radius)[0]


def _lamps_near(state: WorldState, static_map: StaticMap, heads_xyzyaw: np.ndarray, near_xy,
                radius: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`lamp_boxes` and the distance of each lamp's head from ``near_xy``."""
    if len(heads_xyzyaw) == 0:
        return np.zeros((0, 10)), np.zeros(0)
    dist = np.hypot(heads_xyzyaw[:, 0] - near_xy[0], heads_xyzyaw[:, 1] - near_xy[1])
    near = np.flatnonzero(dist <= radius)
    heads, tls = static_map.signal_heads, state.tls_states
    lamps = [lamp_of_state(_link_state(tls.get(heads[i].tls_id, ""), heads[i].link_index)) for i in near]
    lit = [k for k, lamp in enumerate(lamps) if lamp is not None]
    if not lit:
        return np.zeros((0, 10)), np.zeros(0)
    h = heads_xyzyaw[near[lit]]
    names = [lamps[k] for k in lit]
    zc = h[:, 2] + np.array([LAMP_OFFSETS[n] for n in names])
    off = HOUSING_DEPTH / 2 + LAMP_DEPTH / 2
    out = np.empty((len(lit), 10))
    out[:, 0] = h[:, 0] + off * np.cos(h[:, 3])
    out[:, 1] = h[:, 1] + off * np.sin(h[:, 3])
    out[:, 2] = h[:, 3]
    out[:, 3], out[:, 4] = LAMP_DEPTH, LAMP_SIZE
    out[:, 5], out[:, 6] = zc - LAMP_SIZE / 2, zc + LAMP_SIZE / 2
    out[:, 7:10] = [LAMP_RGB[n] for n in names]
    return out, dist[near[lit]]


def _link_state(states: str, index: int) -> str:
    return states[index] if 0 <= index < len(states) else "o"


@dataclass
class _DynamicParts:
    """A frame's actor boxes (12 triangles each) and lit lamps near a point, with each one's distance from it."""

    radius: float
    actor_dist: np.ndarray
    actors: Mesh
    lamp_dist: np.ndarray
    lamps: Mesh

    def within(self, radius: float) -> Mesh:
        """What :func:`dynamic_mesh` builds for ``radius`` (at most the parts' own) at the same point, box for box."""
        keep_actors, keep_lamps = self.actor_dist <= radius + 10.0, self.lamp_dist <= radius
        return Mesh.concat([_boxes(self.actors, keep_actors), _boxes(self.lamps, keep_lamps)])


def _boxes(mesh: Mesh, keep: np.ndarray) -> Mesh:
    """The boxes of a mesh of 12-triangle boxes where ``keep`` holds."""
    if keep.all():
        return mesh
    tri = np.repeat(keep, 12)
    return Mesh(mesh.tris[tri], mesh.rgb[tri], mesh.sem[tri])


def _dynamic_parts(state: WorldState, static_map: StaticMap, heads_xyzyaw: np.ndarray, near_xy, radius: float) -> _DynamicParts:
    act = scene_actors(state, static_map)
    actors, actor_dist = Mesh.empty(), np.zeros(0)
    if len(act):
        dist = np.hypot(act.x - near_xy[0], act.y - near_xy[1])
        keep = dist <= radius + 10.0
        if keep.any():
            a = act.select(keep)
            actors, actor_dist = box_mesh(a.x, a.y, a.yaw, a.length, a.width, np.zeros(len(a)), a.height,
                                          actor_rgb(a.kind), actor_sem(a.kind)), dist[keep]
    lamps, lamp_dist = _lamps_near(state, static_map, heads_xyzyaw, near_xy, radius)
    lamp_mesh = Mesh.empty()
    if len(lamps):
        tris = box_triangles(lamps[:, 0], lamps[:, 1], lamps[:, 2], lamps[:, 3], lamps[:, 4], lamps[:, 5], lamps[:, 6])
        # lamps are emissive: no shading, so a lit head shows its pure colour
        rgb = np.repeat(lamps[:, 7:10], 12, axis=0).astype(np.uint8)
        lamp_mesh = Mesh(tris, rgb, np.full(len(tris), Sem.TRAFFIC_LIGHT, np.uint8))
    return _DynamicParts(radius, actor_dist, actors, lamp_dist, lamp_mesh)


# the last frame's parts, with the objects they were built from (held: identity cannot be reused) and the point
_last_dynamic: tuple = (((), None), None)


def dynamic_mesh(state: WorldState, static_map: StaticMap, heads_xyzyaw: np.ndarray, near_xy, radius: float) -> Mesh:
    """Actors (3-D boxes of their real size, coloured by kind) and lit signal lamps near ``near_xy``.

    A frame's cameras share one build: a camera at the same point with a radius no longer than the first one's takes
    the first one's boxes within its radius (the default front and focus cameras sit at one point)."""
    global _last_dynamic
    objects, point = (state.actors, state.tls_states, static_map, heads_xyzyaw), (float(near_xy[0]), float(near_xy[1]))
    (held, held_point), parts = _last_dynamic
    if not (len(held) == len(objects) and all(a is b for a, b in zip(held, objects)) and held_point == point
            and radius <= parts.radius):
        parts = _dynamic_parts(state, static_map, heads_xyzyaw, near_xy, radius)
        _last_dynamic = ((objects, point), parts)
    return parts.within(radius)


# ---------------------------------------------------------------------- per-town cache
class TownGeometry:
    """Everything static the renderers need for one town, built once."""

    def __init__(self, static_map: StaticMap):
        self.static_map = static_map
        self.mesh = TiledMesh.build(build_static_mesh(static_map))
        self.heads = spread_signal_heads(static_map)
        self.boxes = static_boxes(static_map)  # (K, 8)
        walls, polys, offs, heights = [], [], [0], []
        for poly, h in zip(static_map.buildings, static_map.building_heights):
            ring = dedupe(np.asarray(poly, np.float64))
            if len(ring) < 3:
                continue
            if np.linalg.norm(ring[0] - ring[-1]) > 1e-6:
                ring = np.vstack([ring, ring[:1]])
            b = len(heights)
            for p, q in zip(ring[:-1], ring[1:]):
                walls.append([p[0], p[1], q[0], q[1], float(h), b])
            polys.append(ring)
            offs.append(offs[-1] + len(ring))
            heights.append(float(h))
        self.walls = np.array(walls, np.float64).reshape(-1, 6)  # x0, y0, x1, y1, height, building index
        w = self.walls  # each wall's midpoint and half length: the LiDAR's per-frame range test reads them
        self.wall_mid = 0.5 * (w[:, 0:2] + w[:, 2:4])
        self.wall_half = 0.5 * np.hypot(w[:, 2] - w[:, 0], w[:, 3] - w[:, 1])
        self.roof_xy = np.concatenate(polys) if polys else np.zeros((0, 2))
        self.roof_offsets = np.array(offs, np.int64)
        self.roof_heights = np.array(heights, np.float64)
        if len(polys):
            self.roof_centre = np.array([p.mean(0) for p in polys])
            self.roof_radius = np.array([np.linalg.norm(p - p.mean(0), axis=1).max() for p in polys])
        else:
            self.roof_centre, self.roof_radius = np.zeros((0, 2)), np.zeros(0)


_GEOMETRY: dict[int, TownGeometry] = {}


def town_geometry(static_map: StaticMap) -> TownGeometry:
    """Cached per StaticMap object (the cache holds the map, so its id cannot be reused)."""
    if static_map is None:
        raise ValueError("no static map: the frame's town map is missing")
    g = _GEOMETRY.get(id(static_map))
    if g is None or g.static_map is not static_map:
        if len(_GEOMETRY) >= 8:
            _GEOMETRY.pop(next(iter(_GEOMETRY)))
        g = _GEOMETRY[id(static_map)] = TownGeometry(static_map)
    return g
