"""Pinhole RGB (+ semantic) cameras drawn from the scene mesh with a depth buffer.

Two backends draw the same triangles with the same projection and pixel-centre rule:

* ``gl``: moderngl on a headless EGL context (Mesa llvmpipe on CPU); needs Debian's
  ``libegl1 libgl1``;
* ``numba``: a pure numba rasteriser, used where no EGL library is present.

Camera model: x right, y down, z forward; pixel (u, v) has its centre at
``u + 0.5 = cx + fx * X / Z`` with ``cx = W / 2``, ``fx = (W / 2) / tan(fov / 2)`` and
square pixels (``fy = fx``), like CARLA's RGB camera.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from pipelines.sensors.base import Sensor, SensorError, TensorSpec, frame_label, require_map
from pipelines.sensors.mesh import Mesh
from pipelines.sensors.params import CameraParams
from pipelines.sensors.raster import rasterise
from pipelines.sensors.scene import SKY_RGB, dynamic_mesh, town_geometry
from pipelines.world.state import WorldState
from pipelines.world.static_map import StaticMap

log = logging.getLogger(__name__)
NEAR = 0.1

_VERT = """
#version 330
uniform mat4 mvp;
in vec3 in_pos;
in vec3 in_rgb;
in float in_sem;
flat out vec3 v_rgb;
flat out float v_sem;
void main() {
    gl_Position = mvp * vec4(in_pos, 1.0);
    v_rgb = in_rgb;
    v_sem = in_sem;
}
"""
_FRAG = """
#version 330
flat in vec3 v_rgb;
flat in float v_sem;
layout(location = 0) out vec4 f_rgb;
layout(location = 1) out float f_sem;
void main() {
    f_rgb = vec4(v_rgb, 1.0);
    f_sem = v_sem;
}
"""

_GL_STATE: dict = {}


def gl_context():
    """The process's one headless EGL context and shader program (raises if EGL is absent)."""
    if "ctx" not in _GL_STATE:
        if "error" in _GL_STATE:
            raise _GL_STATE["error"]
        try:
            import moderngl

            ctx = moderngl.create_standalone_context(backend="egl")
            prog = ctx.program(vertex_shader=_VERT, fragment_shader=_FRAG)
        except Exception as e:  # noqa: BLE001 - any failure means: no GL here
            _GL_STATE["error"] = RuntimeError(
                f"no headless OpenGL (EGL) context: {e}. Install Debian's libegl1 libgl1 "
                "(apt-get install -y --no-install-recommends libegl1 libgl1) or use camera_backend: numba")
            raise _GL_STATE["error"] from e
        _GL_STATE["ctx"], _GL_STATE["prog"] = ctx, prog
    return _GL_STATE["ctx"], _GL_STATE["prog"]


def gl_available() -> bool:
    """Whether a headless OpenGL context can be made here (else the CPU renderer is used)."""
    try:
        gl_context()
        return True
    except RuntimeError:
        return False


def camera_pose(state: WorldState, p: CameraParams) -> tuple[np.ndarray, np.ndarray]:
    """World position (3,) and rotation R (3, 3) whose rows are the camera's right, down, forward axes."""
    e = state.ego
    c, s = math.cos(e.yaw), math.sin(e.yaw)
    pos = np.array([e.x + c * p.x - s * p.y, e.y + s * p.x + c * p.y, p.z])
    yw = e.yaw + math.radians(p.yaw_deg)
    pt = math.radians(p.pitch_deg)
    fwd = np.array([math.cos(yw) * math.cos(pt), math.sin(yw) * math.cos(pt), math.sin(pt)])
    left = np.array([-math.sin(yw), math.cos(yw), 0.0])
    up = np.array([-math.cos(yw) * math.sin(pt), -math.sin(yw) * math.sin(pt), math.cos(pt)])
    return pos, np.stack([-left, -up, fwd])


def intrinsics(p: CameraParams) -> tuple[float, float, float, float]:
    """The pinhole intrinsics ``(fx, fy, cx, cy)`` of a camera."""
    fx = (p.width / 2.0) / math.tan(math.radians(p.fov_deg) / 2.0)
    return fx, fx, p.width / 2.0, p.height / 2.0


def project(state: WorldState, p: CameraParams, xyz_world: np.ndarray) -> np.ndarray:
    """World points (N, 3) -> continuous pixel coordinates (N, 2) and depth (N,) as an (N, 3) array."""
    pos, R = camera_pose(state, p)
    cam = (np.asarray(xyz_world, np.float64) - pos) @ R.T
    fx, fy, cx, cy = intrinsics(p)
    return np.stack([cx + fx * cam[:, 0] / cam[:, 2], cy + fy * cam[:, 1] / cam[:, 2], cam[:, 2]], 1)


def _vertex_data(mesh: Mesh, origin: np.ndarray) -> bytes:
    n = len(mesh)
    v = np.empty((n, 3, 7), np.float32)
    v[:, :, 0:3] = mesh.tris - origin
    v[:, :, 3:6] = (mesh.rgb.astype(np.float32) / 255.0)[:, None, :]
    v[:, :, 6] = (mesh.sem.astype(np.float32) / 255.0)[:, None]
    return v.tobytes()


class _GLBackend:
    def __init__(self, p: CameraParams):
        ctx, self.prog = gl_context()
        self.ctx = ctx
        self.p = p
        size = (p.width, p.height)
        self.fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer(size, 4), ctx.renderbuffer(size, 1)],
                                   depth_attachment=ctx.depth_renderbuffer(size))
        self.dyn_vbo = ctx.buffer(reserve=7 * 4 * 3 * 4096, dynamic=True)
        self.dyn_vao = ctx.vertex_array(self.prog, [(self.dyn_vbo, "3f 3f 1f", "in_pos", "in_rgb", "in_sem")])
        fx, fy, _, _ = intrinsics(p)
        n, f = NEAR, p.max_distance
        self.proj = np.array([[2 * fx / p.width, 0, 0, 0], [0, 2 * fy / p.height, 0, 0],
                              [0, 0, (f + n) / (n - f), 2 * f * n / (n - f)], [0, 0, -1, 0]])

    def _static(self, geom):
        key = ("gl_static", id(self.ctx))
        cached = getattr(geom, "_gl_cache", None)
        if cached is None or cached[0] != key:
            origin = np.array([geom.static_map.bounds[0], geom.static_map.bounds[1], 0.0])
            vbo = self.ctx.buffer(_vertex_data(geom.mesh.mesh, origin)) if len(geom.mesh.mesh) else None
            vao = self.ctx.vertex_array(self.prog, [(vbo, "3f 3f 1f", "in_pos", "in_rgb", "in_sem")]) if vbo else None
            cached = (key, origin, vbo, vao)
            geom._gl_cache = cached
        return cached[1], cached[3]

    def draw(self, state, geom, pos, R, static_runs, dyn: Mesh):
        origin, vao = self._static(geom)
        view = np.eye(4)
        view[:3, :3] = R
        view[:3, 3] = -R @ (pos - origin)
        flip = np.diag([1.0, -1.0, -1.0, 1.0])  # camera (right, down, forward) -> GL eye (right, up, back)
        mvp = (self.proj @ flip @ view).astype(np.float32)
        self.prog["mvp"].write(mvp.T.tobytes())
        ctx = self.ctx
        self.fbo.use()
        ctx.enable(ctx.DEPTH_TEST)
        ctx.disable(ctx.CULL_FACE)
        self.fbo.clear(*(c / 255.0 for c in SKY_RGB), 1.0, depth=1.0)  # both attachments get the sky value
        if vao is not None:
            for first, count in static_runs:
                vao.render(first=3 * first, vertices=3 * count)
        if len(dyn):
            data = _vertex_data(dyn, origin)
            if len(data) > self.dyn_vbo.size:
                self.dyn_vbo.orphan(len(data) * 2)
            self.dyn_vbo.write(data)
            self.dyn_vao.render(vertices=3 * len(dyn))
        W, H = self.p.width, self.p.height
        rgb = np.frombuffer(self.fbo.read(components=3, attachment=0), np.uint8).reshape(H, W, 3)[::-1].copy()
        sem = None
        if self.p.semantic:
            sem = np.frombuffer(self.fbo.read(components=1, attachment=1, dtype="f1"), np.uint8).reshape(H, W)[::-1].copy()
            sem[sem == SKY_RGB[0]] = 0  # the cleared (sky) value; class ids are all far below it
        return rgb, sem


class _NumbaBackend:
    def __init__(self, p: CameraParams):
        self.p = p

    def draw(self, state, geom, pos, R, static_runs, dyn: Mesh):
        p = self.p
        idx = [np.arange(s, s + c) for s, c in static_runs]
        sm = geom.mesh.mesh
        if idx:
            i = np.concatenate(idx)
            mesh = Mesh.concat([Mesh(sm.tris[i], sm.rgb[i], sm.sem[i]), dyn])
        else:
            mesh = dyn
        rgb = np.empty((p.height, p.width, 3), np.uint8)
        rgb[:] = SKY_RGB
        sem = np.zeros((p.height, p.width), np.uint8)
        zbuf = np.zeros((p.height, p.width), np.float64)
        if len(mesh):
            cam = (mesh.tris - pos) @ R.T
            fx, fy, cx, cy = intrinsics(p)
            rasterise(np.ascontiguousarray(cam), mesh.rgb, mesh.sem, fx, fy, cx, cy, NEAR, p.max_distance, rgb, sem, zbuf)
        return rgb, (sem if p.semantic else None)


class Camera(Sensor):
    """``<name>_rgb`` (H, W, 3) uint8 and, with ``semantic``, ``<name>_semantic`` (H, W) uint8 of :class:`Sem`."""

    def __init__(self, params: CameraParams, backend: str = "auto"):
        self.params = params
        self.name = params.name
        if backend == "auto":
            backend = "gl" if gl_available() else "numba"
            if backend == "numba":
                log.warning("camera %s: no EGL context, using the numba rasteriser (%s)", self.name, _GL_STATE.get("error"))
        self.backend_name = backend
        self._backend = _GLBackend(params) if backend == "gl" else _NumbaBackend(params)

    def spec(self) -> dict[str, TensorSpec]:
        p = self.params
        out = {f"{self.name}_rgb": TensorSpec((p.height, p.width, 3), "uint8")}
        if p.semantic:
            out[f"{self.name}_semantic"] = TensorSpec((p.height, p.width), "uint8")
        return out

    def render(self, state: WorldState, static_map: StaticMap) -> dict[str, np.ndarray]:
        static_map = require_map(state, static_map)
        geom = town_geometry(static_map)
        pos, R = camera_pose(state, self.params)
        if not np.all(np.isfinite(pos)):
            raise SensorError(f"frame {frame_label(state)}: ego pose is not finite")
        radius = self.params.max_distance
        runs = geom.mesh.ranges_near(pos[0], pos[1], radius)
        dyn = dynamic_mesh(state, static_map, geom.heads, pos[:2], radius)
        rgb, sem = self._backend.draw(state, geom, pos, R, runs, dyn)
        out = {f"{self.name}_rgb": rgb}
        if self.params.semantic:
            out[f"{self.name}_semantic"] = sem
        return out
