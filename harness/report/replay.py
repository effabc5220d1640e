"""run.html: a Meshcat replay of one run, Drake's Meshcat recording
published as a self-contained page (three.js inlined: no server, no
network).

Drawn: the robot (the URDF's box visuals, posed as recorded), the
obstacles, the planned footsteps (blue), the footsteps of the plan in force
(green; each corrected set visible while it is in force), the footprints as
the feet land (red), the measured ZMP (a red ball) and the support polygon
(orange, one outline per support phase, visible during it).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
from pydrake.geometry import Box, Mesh, Meshcat, MeshcatParams, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix

from harness import robots
from harness._core import Model
from harness.report.plots import sole_outline
from harness.sim.cosim import RunRecord

#: Replay frames per second of simulated time.
FPS = 25
BLUE, GREEN, RED, ORANGE = (
    Rgba(0.15, 0.35, 0.85, 1),
    Rgba(0.1, 0.6, 0.2, 1),
    Rgba(0.85, 0.1, 0.1, 1),
    Rgba(0.95, 0.5, 0.0, 1),
)


def _loop(pts2: np.ndarray, z: float) -> np.ndarray:
    """A closed outline at height z, as Meshcat's 3 × N vertices."""
    closed = np.vstack([pts2, pts2[:1]])
    return np.vstack([closed.T, np.full(len(closed), z)])


def _soles(record: RunRecord, steps, z: float) -> np.ndarray:
    """Every sole outline of `steps` (side, x, y, yaw) as one segment list."""
    segs = []
    for side, x, y, yaw in steps:
        o = sole_outline(record.sole_outline, int(side), x, y, yaw)
        for a, b in zip(o, np.roll(o, -1, axis=0)):
            segs += [[*a, z], [*b, z]]
    return np.array(segs).T


def _visible(mc: Meshcat, path: str, t0: float, t1: float | None, end: float) -> None:
    """`path` shown over [t0, t1) of the replay only."""
    mc.SetProperty(path, "visible", False, 0.0)
    mc.SetProperty(path, "visible", True, max(t0, 0.0))
    if t1 is not None and t1 < end:
        mc.SetProperty(path, "visible", False, t1)


def _draw_robot(mc: Meshcat, model: Model) -> None:
    grey = Rgba(0.75, 0.75, 0.8, 1)
    for name, pose, size in model.visual_boxes():
        mc.SetObject(f"/robot/{name}/box", Box(*size), grey)
        mc.SetTransform(f"/robot/{name}/box", RigidTransform(np.asarray(pose)))
    for k, (name, pose, path, scale) in enumerate(model.visual_meshes()):
        mc.SetObject(f"/robot/{name}/mesh{k}", Mesh(path, np.asarray(scale)), grey)
        mc.SetTransform(f"/robot/{name}/mesh{k}", RigidTransform(np.asarray(pose)))


def _draw_obstacles(mc: Meshcat, obstacles: list) -> None:
    for ob in obstacles:
        sx, sy, sz = ob["size"]
        mc.SetObject(f"/world/obstacles/{ob['name']}", Box(sx, sy, sz), Rgba(0.55, 0.38, 0.2, 1))
        mc.SetTransform(
            f"/world/obstacles/{ob['name']}",
            RigidTransform(RotationMatrix.MakeZRotation(ob.get("yaw", 0.0)), [*ob["center"], sz / 2]),
        )


class LiveView:
    """The live view of `harness run`: the robot in a Meshcat server as it walks,
    then the run's whole replay in the same page. It listens on `host`
    only: localhost unless asked otherwise, since Meshcat has no
    authentication."""

    def __init__(self, obstacles: list, robot: str = robots.DEFAULT_ROBOT, host: str = "localhost"):
        self.mc = Meshcat(MeshcatParams(host=host))
        _draw_robot(self.mc, robots.load(robot))
        _draw_obstacles(self.mc, obstacles)
        self.mc.SetCameraPose(*CAMERA)

    @property
    def url(self) -> str:
        return self.mc.web_url()

    def bodies(self, t: float, names: list, poses: np.ndarray) -> None:
        for name, m in zip(names, poses):
            self.mc.SetTransform(f"/robot/{name}", RigidTransform(m))


#: Behind the start and above it, looking down the first corridor.
CAMERA = (np.array([-1.3, -0.4, 1.9]), np.array([0.9, 0.5, 0.3]))


def publish(record: RunRecord, mc: Meshcat) -> None:
    """Draws `record` into `mc` and publishes it as Meshcat's recording."""
    if not record.body_poses:
        raise ValueError("the run kept no body poses (SimOptions(record_bodies=False)): nothing to replay")
    mc.Delete()
    mc.DeleteRecording()
    mc.StartRecording(frames_per_second=FPS, set_visualizations_while_recording=False)
    end = float(record.t[-1])
    _draw_robot(mc, robots.load(record.setup.robot))
    _draw_obstacles(mc, record.obstacles)
    mc.SetLineSegments("/plan/footsteps", *_pairs(_soles(record, record.footsteps, 0.002)), 2.0, BLUE)
    # The footsteps in force: the plan's own until the first correction, then each corrected set.
    sets = [(0.0, record.footsteps)] + [(t, steps) for t, steps in record.plan_footsteps]
    for k, (t0, steps) in enumerate(sets):
        path = f"/plan/in_force/{k}"
        mc.SetLineSegments(path, *_pairs(_soles(record, steps, 0.004)), 2.0, GREEN)
        _visible(mc, path, t0, sets[k + 1][0] if k + 1 < len(sets) else None, end)
    for k, (_step, side, _, (x, y, yaw)) in enumerate(record.landings):
        path = f"/actual/footprints/{k}"
        mc.SetLine(path, _loop(sole_outline(record.sole_outline, side, x, y, yaw), 0.006), 2.0, RED)
        _visible(mc, path, record.landing_times[k], None, end)
    mc.SetObject("/measured/zmp", Sphere(0.012), RED)
    _support_polygons(record, mc, end)
    names = record.body_names
    for t_pose, poses in record.body_poses:
        for name, m in zip(names, poses):
            mc.SetTransform(f"/robot/{name}", RigidTransform(m), float(t_pose))
        k = min(int(round(t_pose / record.setup.control_dt)) - 1, len(record.t) - 1)
        zmp = record.cop[k]
        if np.all(np.isfinite(zmp)):
            mc.SetTransform("/measured/zmp", RigidTransform([*zmp, 0.008]), float(t_pose))
    mc.SetCameraPose(*CAMERA)
    mc.StopRecording()
    mc.PublishRecording()


def _pairs(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Meshcat's SetLineSegments takes the segments' starts and ends apart."""
    return vertices[:, 0::2], vertices[:, 1::2]


def _support_polygons(record: RunRecord, mc: Meshcat, end: float) -> None:
    """One outline per stretch of ticks with the same support polygon."""
    k, n, shown = 0, len(record.t), 0
    while k < n:
        hull = record.hulls[k]
        j = k + 1
        while j < n and _same(record.hulls[j], hull):
            j += 1
        if hull is not None and len(hull) >= 3:
            path = f"/measured/support/{shown}"
            mc.SetLine(path, _loop(np.asarray(hull), 0.003), 3.0, ORANGE)
            _visible(mc, path, float(record.t[k]), float(record.t[j]) if j < n else None, end)
            shown += 1
        k = j


def _same(a, b) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return len(a) == len(b) and np.allclose(a, b, atol=5e-3)


def write(record: RunRecord, path: Path) -> None:
    """DIR/run.html for `record`. Drake's Meshcat always serves; this one
    listens on localhost and says nothing, as only its page is wanted."""
    drake = logging.getLogger("drake")  # pydrake routes Drake's log through it
    level = drake.level
    drake.setLevel(logging.WARNING)
    try:
        mc = Meshcat(MeshcatParams(host="localhost"))
    finally:
        drake.setLevel(level)
    publish(record, mc)
    Path(path).write_text(mc.StaticHtml())


def chromium() -> str | None:
    """The system's Chromium, which Playwright drives (it downloads none)."""
    import shutil

    return shutil.which("chromium") or shutil.which("chromium-browser")


def screenshots(
    html: Path, moments: list[tuple[float, bool]], size: tuple[int, int] = (800, 600)
) -> tuple[list[bytes], list[str]]:
    """PNG screenshots of `html` in headless Chromium at each (replay time,
    robot shown), and the page's script errors."""
    from playwright.sync_api import sync_playwright

    exe = chromium()
    if exe is None:
        raise RuntimeError("no chromium on PATH (Debian: apt-get install chromium)")
    errors: list[str] = []
    shots = []
    with sync_playwright() as p:
        # Software WebGL: no GPU in a headless machine.
        browser = p.chromium.launch(
            executable_path=exe, args=["--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"]
        )
        page = browser.new_page(viewport={"width": size[0], "height": size[1]})
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.goto(Path(html).resolve().as_uri())
        page.wait_for_function("typeof viewer !== 'undefined' && viewer.animator.duration > 0", timeout=60_000)
        for t, robot in moments:
            page.evaluate(
                """([t, robot]) => {
                    viewer.animator.pause();
                    viewer.animator.seek(t);
                    viewer.handle_command({type: "set_property", path: "/robot", property: "visible", value: robot});
                    viewer.set_dirty();
                }""",
                [t, robot],
            )
            page.wait_for_timeout(500)
            shots.append(page.screenshot())
        browser.close()
    return shots, errors
