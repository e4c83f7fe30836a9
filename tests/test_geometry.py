import math

import numpy as np
import pytest

from pipelines.world.geometry import (
    Box,
    PolygonSet,
    box_circles_overlap,
    box_contacts,
    box_corners,
    box_polygon_overlap,
    boxes_overlap,
    crosses_stop_line,
    footprint_on_drivable,
    footprint_outside_fraction,
    points_in_polygon,
    reframe,
    segments_intersect,
    signed_distance_along,
)
from pipelines.world.static_map import LaneGeom, StaticMap


def overlap(a: Box, b: Box) -> bool:
    return a.overlaps(b)


def test_corners_of_rotated_box():
    c = box_corners(1.0, 2.0, math.pi / 2, 4.0, 2.0)
    # heading north: front-left corner is at (x - w/2, y + l/2)
    np.testing.assert_allclose(c[0], [0.0, 4.0], atol=1e-12)
    np.testing.assert_allclose(c[2], [2.0, 0.0], atol=1e-12)
    assert box_corners([0, 1], [0, 1], [0, 0], [4, 4], [2, 2]).shape == (2, 4, 2)


def test_touching_boxes_overlap_and_separated_do_not():
    a = Box(0, 0, 0, 4, 2)
    assert overlap(a, Box(4.0, 0, 0, 4, 2))  # edges touch
    assert not overlap(a, Box(4.01, 0, 0, 4, 2))
    assert overlap(a, Box(0, 2.0, 0, 4, 2))
    assert not overlap(a, Box(0, 2.01, 0, 4, 2))


def test_a_grown_box_reaches_a_box_its_margin_covers_and_no_farther():
    a = Box(0, 0, 0.3, 4, 2)
    b = Box(-2.6 * math.sin(0.3), 2.6 * math.cos(0.3), 0.3, 4, 2)  # beside a, turned alike: its side 0.6 m from a's
    assert not overlap(a, b) and overlap(a.grown(0.61), b) and not overlap(a.grown(0.59), b)
    assert a.grown(0.5) == Box(0, 0, 0.3, 5.0, 3.0)


def test_rotated_boxes_need_all_four_axes():
    a = Box(0, 0, 0, 4, 2)
    # a box rotated 45 deg whose corner pokes into a's side
    d = 0.5 * math.hypot(2, 2)  # half diagonal of a 2x2 square
    assert overlap(a, Box(0, 1.0 + d - 0.05, math.pi / 4, 2, 2))
    assert not overlap(a, Box(0, 1.0 + d + 0.05, math.pi / 4, 2, 2))
    # separated only along the rotated box's own axis (a's axes both overlap)
    b = Box(2.0 + 1.2, 1.0 + 1.2, math.pi / 4, 3.0, 0.4)
    assert not overlap(a, b)
    assert not overlap(b, a)  # symmetric
    assert overlap(a, Box(2.6, 1.6, math.pi / 4, 3.0, 0.4))


def test_contained_box_overlaps():
    assert overlap(Box(0, 0, 0.3, 10, 6), Box(0.5, 0.2, 1.0, 1, 0.5))
    assert overlap(Box(0.5, 0.2, 1.0, 1, 0.5), Box(0, 0, 0.3, 10, 6))


def test_one_against_many_is_vectorised_and_prefiltered():
    rng = np.random.default_rng(0)
    n = 500
    x, y = rng.uniform(-30, 30, n), rng.uniform(-30, 30, n)
    yaw, ln, wd = rng.uniform(-np.pi, np.pi, n), rng.uniform(1, 5, n), rng.uniform(0.5, 2, n)
    box = Box(0.0, 0.0, 0.4, 4.6, 1.9)
    fast = boxes_overlap(box, x, y, yaw, ln, wd)
    # reference: box vs polygon test (edge crossings + containment), independent of the SAT code
    slow = np.array([box_polygon_overlap(box, box_corners(x[i], y[i], yaw[i], ln[i], wd[i])) for i in range(n)])
    np.testing.assert_array_equal(fast, slow)
    assert 0 < fast.sum() < n


def test_box_vs_polygon_convex_and_concave():
    box = Box(0, 0, 0, 4, 2)
    square = np.array([[3, -1], [6, -1], [6, 1], [3, 1]], float)
    assert not box_polygon_overlap(box, square + [0.5, 0])  # 1.5 m gap from the front bumper at x=2... 3.5-2
    assert box_polygon_overlap(box, square - [1.2, 0])
    # L-shaped building whose notch holds the box: no overlap although the bounding box covers it
    ell = np.array([[-5, -5], [5, -5], [5, -2], [-3, -2], [-3, 5], [-5, 5]], float)
    assert not box_polygon_overlap(box, ell)
    assert box_polygon_overlap(Box(0, -1.5, 0, 4, 2), ell)
    # box fully inside a big polygon, polygon fully inside the box
    assert box_polygon_overlap(box, np.array([[-10, -10], [10, -10], [10, 10], [-10, 10]], float))
    assert box_polygon_overlap(box, np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1]], float))
    with pytest.raises(ValueError, match="at least 3"):
        box_polygon_overlap(box, np.array([[0, 0], [1, 1]], float))


def test_polygon_set_prefilter():
    polys = [np.array([[x, 10], [x + 5, 10], [x + 5, 15], [x, 15]], float) for x in range(0, 100, 10)]
    ps = PolygonSet(polys)
    assert ps.overlapping(Box(2, 9.5, 0, 4, 2)).tolist() == [0]
    assert ps.overlapping(Box(50, 0, 0, 4, 2)).tolist() == []
    assert PolygonSet([]).overlapping(Box(0, 0, 0, 1, 1)).size == 0


def test_box_vs_circle():
    box = Box(0, 0, math.pi / 2, 4, 2)  # heading north: spans x in [-1, 1], y in [-2, 2]
    hits = box_circles_overlap(box, [1.2, 1.3, 0.0, 1.1], [0.0, 0.0, 2.15, 2.1], [0.2, 0.2, 0.2, 0.1])
    assert hits.tolist() == [True, False, True, False]  # last one: corner distance sqrt(0.02) > 0.1


class Columns:
    """Actor columns as :class:`pipelines.world.state.Actors` has them, for the geometry alone."""

    def __init__(self, x, y, length, width):
        self.x, self.y = np.asarray(x, float), np.asarray(y, float)
        self.yaw, self.length, self.width = np.zeros(len(self.x)), np.asarray(length, float), np.asarray(width, float)

    def __len__(self) -> int:
        return len(self.x)


def test_box_contacts_names_every_actor_building_and_pole_touched():
    actors = Columns([3.9, 5.0, 0.0], [0.0, 0.0, 1.7], [4.0, 4.0, 1.0], [2.0, 2.0, 1.0])
    buildings = PolygonSet([np.array([[-5, -6], [5, -6], [5, -1.05], [-5, -1.05]], float),
                            np.array([[-5, 1.2], [5, 1.2], [5, 4], [-5, 4]], float)])
    poles = np.array([[0.0, -1.1, 0.2, 5.0], [2.1, 1.1, 0.2, 5.0], [30.0, 0.0, 0.5, 5.0]])
    hit = box_contacts(Box(0, 0, 0, 4, 2), actors, buildings, poles)  # x in [-2, 2], y in [-1, 1]
    assert hit.actors.tolist() == [0] and hit.buildings.tolist() == [] and hit.poles.tolist() == [0, 1] and hit
    wider = box_contacts(Box(0, 0, 0, 4 + 0.6, 2 + 0.6), actors, buildings, poles)  # 0.3 m clearance each side
    assert wider.actors.tolist() == [0, 2] and wider.buildings.tolist() == [0, 1] and wider.poles.tolist() == [0, 1]
    assert not box_contacts(Box(100, 100, 0, 4, 2), Columns([], [], [], []), PolygonSet([]), np.zeros((0, 4)))


def test_points_in_polygon_and_segments():
    tri = np.array([[0, 0], [4, 0], [0, 4]], float)
    assert points_in_polygon([[1, 1], [3, 3], [-1, 1]], tri).tolist() == [True, False, False]
    assert segments_intersect([0, 0], [2, 2], [0, 2], [2, 0])
    assert not segments_intersect([0, 0], [1, 1], [2, 2], [3, 0])
    assert segments_intersect([0, 0], [1, 0], [1, 0], [1, 5])  # touching end


def straight_road_map() -> StaticMap:
    lane = LaneGeom("e0_0", "e0", "road", np.array([[0.0, 0.0], [100.0, 0.0]]), 3.2)
    return StaticMap("T", [lane], {}, [], np.zeros(0), np.zeros((0, 4)), np.zeros((0, 6)), [], (0, -10, 100, 10))


def test_footprint_on_and_off_road():
    m = straight_road_map()
    assert footprint_on_drivable(Box(50, 0, 0, 4.6, 1.9), m.drivable)
    assert footprint_outside_fraction(Box(50, 0, 0, 4.6, 1.9), m.drivable) == 0.0
    half_off = Box(50, 1.6, 0, 4.6, 2.0)  # centre on the road edge: half the width outside
    assert footprint_outside_fraction(half_off, m.drivable) == pytest.approx(0.5, abs=1e-6)
    assert not footprint_on_drivable(half_off, m.drivable)
    assert footprint_on_drivable(half_off, m.drivable, tolerance=0.6)
    assert footprint_outside_fraction(Box(50, 8, 0, 4.6, 1.9), m.drivable) == pytest.approx(1.0)


def test_stop_line_crossing_along_heading():
    # stop line at x=10 for traffic heading east, lane half width 1.6
    assert signed_distance_along(12.0, 5.0, 10.0, 0.0, 0.0) == pytest.approx(2.0)
    assert signed_distance_along(10.0, 7.0, 10.0, 0.0, math.pi / 2) == pytest.approx(7.0)
    assert crosses_stop_line((9.5, 0.0), (10.5, 0.3), 10.0, 0.0, 0.0, 1.6)
    assert crosses_stop_line((9.5, 0.0), (10.0, 0.0), 10.0, 0.0, 0.0, 1.6)  # reaching the line counts
    assert not crosses_stop_line((10.0, 0.0), (11.0, 0.0), 10.0, 0.0, 0.0, 1.6)  # already past
    assert not crosses_stop_line((10.5, 0.0), (9.5, 0.0), 10.0, 0.0, 0.0, 1.6)  # backwards
    assert not crosses_stop_line((9.5, 3.0), (10.5, 3.0), 10.0, 0.0, 0.0, 1.6)  # next lane over


def test_intrusion_measures_how_far_a_box_reaches_into_a_lane():
    from pipelines.world.intrusion import intrusion, polyline_position

    lane = np.array([[0.0, 0.0], [50.0, 0.0], [100.0, 0.0]])  # a lane along +x, 3.2 m wide
    along, lat = polyline_position(lane, [30.0, 70.0, -5.0], [1.0, -2.0, 0.5])
    assert along == pytest.approx([30.0, 70.0, -5.0]) and lat == pytest.approx([1.0, -2.0, 0.5])

    def box(y, x=40.0):
        return box_corners(x, y, 0.0, 4.6, 1.9)

    assert intrusion(box(-3.2), lane, 1.6) == pytest.approx(1.6 - 2.25)  # centred in the next lane: clear
    assert intrusion(box(-1.9), lane, 1.6) == pytest.approx(1.6 - 0.95)  # 1.3 m off that lane's centre: 0.65 m in
    assert intrusion(box(0.3), lane, 1.6) == pytest.approx(3.2)  # astride the centre line: all of it
    assert intrusion(box(-1.9, x=130.0), lane, 1.6) == -math.inf  # beyond the lane's end


def test_the_krauss_safe_speed_lets_a_follower_stop_behind_its_leader():
    from pipelines.world.intrusion import krauss_safe_speed

    v = krauss_safe_speed(20.0, 5.0, 4.5, 1.0)
    # reaction at v, then braking at 4.5 from v must end no farther than the leader's own stop, 20 m ahead
    assert v * 1.0 + v * v / (2 * 4.5) == pytest.approx(20.0 + 5.0 ** 2 / (2 * 4.5))
    assert krauss_safe_speed(0.0, 0.0, 4.5, 1.0) == 0.0 and krauss_safe_speed(-3.0, 0.0, 4.5, 1.0) == 0.0
    assert krauss_safe_speed(1000.0, 5.0, 4.5, 1.0) > 80.0


def test_reframe_keeps_a_point_where_it_is_in_the_world():
    """A point 10 m ahead of an ego at (0, 0) heading east, seen after the ego drove 4 m and turned to face north:
    6 m along its old heading is 6 m to its right now; and back again."""
    from pipelines.world.state import EgoState

    before, after = (0.0, 0.0, 0.0), (4.0, 0.0, math.pi / 2)
    x, y = reframe(np.array([10.0]), np.array([0.0]), before, after)
    assert np.allclose([x[0], y[0]], [0.0, -6.0])
    bx, by = reframe(x, y, after, before)
    assert np.allclose([bx[0], by[0]], [10.0, 0.0])
    rng = np.random.default_rng(3)
    pts, a, b = rng.normal(0, 20, (50, 2)), (3.0, -2.0, 0.7), (-5.0, 8.0, -2.9)
    world_a = EgoState(x=a[0], y=a[1], yaw=a[2], speed=0.0).to_world(pts[:, 0], pts[:, 1])
    world_b = EgoState(x=b[0], y=b[1], yaw=b[2], speed=0.0).to_world(*reframe(pts[:, 0], pts[:, 1], a, b))
    assert np.allclose(world_a, world_b)
