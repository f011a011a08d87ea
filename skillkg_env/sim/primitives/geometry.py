"""Where the primitives put the gripper: grasps, the spoon's orientations, pose arithmetic.

Pure geometry on a world's current state (no stepping). Positions come from
:meth:`~skillkg_env.sim.world.build.World.perceived_position` (the robot is told where objects
are, with the trial's perception error), orientations from the state.

Two grasps. **Side grasps** hold a container by its body (the gripper horizontal, the palm
beside it), so that its mouth stays free for pouring; tipping it is then a roll of the wrist
about the approach axis. **Top-down grasps** hold what has a handle, a tag or a rim to hold:

==========================  ==============================================================
kind                        grasp
==========================  ==============================================================
cylinder package            side, at :data:`SIDE_GRASP_FRACTION` of the height, from the
                            robot's side
box package                 side; an opening at its +x edge: fingers closing along x (so it
                            tips toward the opening), else across its thinner extent
cup                         top-down over the rim (tcp :data:`TOP_GRASP` below the top)
kettle                      top-down on the handle bar, closing across it
spoon                       top-down on the handle near its end, pads just above the table
bag package                 top-down on the paper tag at the top of its string
==========================  ==============================================================
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skillkg_env.sim.frames import mat_of, quat_of, yaw_rotation
from skillkg_env.sim.robot.ik import top_down_quat
from skillkg_env.sim.robot.model import PAD_HALF_HEIGHT
from skillkg_env.sim.world.build import World
from skillkg_env.sim.world.objects import KETTLE_HANDLE_HEIGHT, KETTLE_HANDLE_OUT, spoon_bowl
from skillkg_env.sim.world.packages import TEA_BAG_STRING, TEA_BAG_TAG

TOP_GRASP = 0.018  # m, tcp below an object's top for a grasp over the rim
TABLE_CLEARANCE = 0.0015  # m, pads' lowest point above the table for flat objects
KETTLE_GRASP_RAISE = 0.005  # m, above the kettle's grasp site (palm clear of the handle arm)
RIM_GAP = 0.003  # m, pads' lowest point above a rim they grasp over
FINGER_REACH = 0.045  # m, the open fingers' reach beyond the tcp, horizontally
ORIENTED = ("box", "kettle", "spoon", "bag")  # kinds whose closing axis matters
SIDE_GRASPED = ("cylinder", "box")  # package bodies held by the side
SIDE_GRASP_FRACTION = 0.45  # of the object's height, tcp height of a side grasp
SIDE_GRASP_MIN = 0.05  # m, lowest side grasp (the wrist's coupling clears the table)
SIDE_GRASP_TOP = 0.02  # m, a side grasp stays this far below the top
SIDE_GRASP_PITCH = math.radians(20)  # rad, a side grasp's approach points this far down
SIDE_AZIMUTHS = (0, 30, -30, 60, -60, 90, -90)  # deg, approach headings tried, from radial
SPOON_HEADINGS = (0.0, 30.0, -30.0, 60.0, -60.0)  # deg, spoon headings tried, from radial


@dataclass(frozen=True)
class Grasp:
    """One way to hold an object.

    Attributes:
        point: The tcp's world position at the grasp, m.
        rotation: The tcp's world rotation at the grasp.
        retreat: Unit vector from the grasp to the pre-grasp (and back out), world.
        side: A side grasp (True) or a top-down one.
    """

    point: np.ndarray
    rotation: np.ndarray
    retreat: np.ndarray
    side: bool

    @property
    def quat(self) -> np.ndarray:
        """The tcp's orientation (w, x, y, z)."""
        return quat_of(self.rotation)


def side_grasped(kind: str) -> bool:
    """Whether objects of ``kind`` are held by a side grasp."""
    return kind in SIDE_GRASPED


def grasps(world: World, name: str) -> list[Grasp]:
    """The candidate grasps of object ``name``, the most comfortable first."""
    obj = world.objects[name]
    if side_grasped(obj.kind):
        return _side_grasps(world, name)
    point = _top_point(world, name)
    natural = natural_yaw(point)
    axis = closing_axis(world, name)
    if axis is None:
        yaws = [natural]
    else:
        yaw = math.atan2(-axis[0], axis[1])  # top_down_quat(yaw) closes along (-sin, cos)
        yaw += math.pi * round((natural - yaw) / math.pi)
        yaws = [yaw, yaw + math.pi]
    up = np.array([0.0, 0.0, 1.0])
    return [Grasp(point, mat_of(top_down_quat(y)), up, False) for y in yaws]


def _top_point(world: World, name: str) -> np.ndarray:
    obj = world.objects[name]
    _, rotation = world.pose(name)
    base = world.perceived_position(name)
    x, y, z = obj.size
    if obj.kind == "kettle":
        local = [-(x / 2 + KETTLE_HANDLE_OUT), 0.0, KETTLE_HANDLE_HEIGHT * z + KETTLE_GRASP_RAISE]
    elif obj.kind == "spoon":
        hx, _ = spoon_bowl(y)
        local = [hx + 0.8 * (x - 2 * hx), 0.0, 0.0]
    elif obj.kind == "bag":
        local = [0.0, 0.0, z + TEA_BAG_STRING + TEA_BAG_TAG[2] / 2]
    else:
        local = [0.0, 0.0, z - TOP_GRASP]
    point = base + rotation @ np.asarray(local)
    if obj.kind == "spoon":  # the pads stop above the table, whatever the spoon's tilt
        point[2] = base[2] + TABLE_CLEARANCE + PAD_HALF_HEIGHT
    if obj.host is not None or obj.kind == "bag":  # the fingers stay above any rim below
        point[2] = max(point[2], _rim_below(world, name, point) + PAD_HALF_HEIGHT + RIM_GAP)
    return point


def _rim_below(world: World, name: str, point: np.ndarray) -> float:
    """Height of the highest rim of another object right below ``point`` (or the table)."""
    rim = 0.0
    for other, obj in world.objects.items():
        if other == name:
            continue
        base = world.perceived_position(other)
        if np.linalg.norm(point[:2] - base[:2]) <= obj.size[0] / 2 + FINGER_REACH:
            rim = max(rim, base[2] + obj.size[2])
    return rim


def _side_grasps(world: World, name: str) -> list[Grasp]:
    obj = world.objects[name]
    _, rotation = world.pose(name)
    base = world.perceived_position(name)
    height = obj.size[2]
    grasp_z = min(max(SIDE_GRASP_FRACTION * height, SIDE_GRASP_MIN), height - SIDE_GRASP_TOP)
    point = base + rotation @ np.array([0.0, 0.0, grasp_z])
    radial = math.atan2(point[1], point[0])
    if obj.kind == "box":
        # Approach along the object's y (closing along x, to tip it toward an opening at its
        # +x edge), else along its longer horizontal extent (closing across the thinner).
        along_y = one_sided(world, name) or obj.size[1] > obj.size[0]
        column = rotation[:, 1 if along_y else 0]
        heading = math.atan2(column[1], column[0])
        heading += math.pi * round((radial - heading) / math.pi)
        headings = [heading]
    else:
        headings = [radial + math.radians(a) for a in SIDE_AZIMUTHS]
    out = []
    pitch = SIDE_GRASP_PITCH
    for heading in headings:
        approach = np.array(
            [
                math.cos(heading) * math.cos(pitch),
                math.sin(heading) * math.cos(pitch),
                -math.sin(pitch),
            ]
        )
        closing = np.array([-math.sin(heading), math.cos(heading), 0.0])
        for flip in (1.0, -1.0):  # the two ways round the approach axis
            y_axis = flip * closing
            rot = np.column_stack([np.cross(y_axis, approach), y_axis, approach])
            out.append(Grasp(point, rot, -approach, True))
    return out


def one_sided(world: World, name: str) -> bool:
    """Whether object ``name`` pours from one side, its +x.

    The kettle (its spout) and a package whose opening is at its +x edge do.
    """
    obj = world.objects[name]
    if obj.kind == "kettle":
        return True
    return obj.container is not None and obj.container.opening_at == "edge"


def closing_axis(world: World, name: str) -> np.ndarray | None:
    """Horizontal unit vector the fingers must close along (its y), or None (round objects)."""
    if world.objects[name].kind not in ORIENTED:
        return None
    _, rotation = world.pose(name)
    axis = rotation[:, 1].copy()
    axis[2] = 0.0
    norm = np.linalg.norm(axis)
    return axis / norm if norm > 1e-6 else None


def natural_yaw(point: np.ndarray) -> float:
    """The top-down yaw the arm reaches ``point`` with most comfortably (home faces +x)."""
    return math.atan2(point[1], point[0]) + math.pi / 2


def pour_forward(world: World, name: str, offset) -> list[np.ndarray]:
    """Horizontal directions (object frame) that may face the cup when ``name`` pours.

    A held object tips forward about a horizontal axis: away from the wrist for a side grasp
    (its approach axis; or rolled toward a finger), toward its spout or opening for the kettle
    and the carton (+x), its bowl's tip (-x) for the spoon, across the fingers' closing axis
    otherwise. In order of preference.
    """
    kind = world.objects[name].kind
    rel_rot = offset[1]  # the object's rotation in the tcp frame: rows are tcp axes
    if one_sided(world, name):
        return [np.array([1.0, 0.0, 0.0])]
    if kind == "spoon":  # tip first: its bowl's tip is its -x end
        return [np.array([-1.0, 0.0, 0.0])]
    if side_grasped(kind):  # away from the wrist, else rolled toward either finger
        forward = rel_rot[2, :].copy()
        forward[2] = 0.0
        forward /= np.linalg.norm(forward)
        across = np.cross([0.0, 0.0, 1.0], forward)
        return [forward, across, -across]
    forward = np.cross(rel_rot[1, :], [0.0, 0.0, 1.0])
    forward /= np.linalg.norm(forward)
    return [forward, -forward]


def spoon_rotation(heading: float, pitch: float) -> np.ndarray:
    """The spoon's rotation with its bowl leading along ``heading`` (world, rad), tipped down.

    Its handle (+x) points back along ``heading`` + pi, raised by ``pitch`` rad.
    """
    rz = yaw_rotation(heading + math.pi)
    cp, sp = math.cos(-pitch), math.sin(-pitch)
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    return rz @ ry


def held_offset(world: World, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Pose of held object ``name``'s base frame in the tcp frame: (position, rotation)."""
    tcp_pos, tcp_rot = world.index.tcp_pose(world.data)
    pos, rot = world.pose(name)
    return tcp_rot.T @ (pos - tcp_pos), tcp_rot.T @ rot


def tcp_for(object_pos: np.ndarray, object_rot: np.ndarray, offset) -> tuple[np.ndarray, ...]:
    """The tcp pose (position, quaternion) that puts a held object at a pose.

    Args:
        object_pos: Wanted world position of the object's base frame, m.
        object_rot: Wanted world rotation of the object.
        offset: The object's pose in the tcp frame (:func:`held_offset`).
    """
    rel_pos, rel_rot = offset
    tcp_rot = object_rot @ rel_rot.T
    return object_pos - tcp_rot @ rel_pos, quat_of(tcp_rot)
