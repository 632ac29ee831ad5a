"""Arm presets. Each docstring says where its table comes from."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from pathlib import Path

import numpy as np

from robots.arm import Arm, LinkInertia, dh_transform
from robots.errors import TaskqpError

_DEG = np.pi / 180.0
#: The shipped URDFs, their licences and provenance (robots/data/PROVENANCE.md).
DATA = Path(__file__).resolve().parent / "data"

#: Kinova Jaco2 j2s7s300 link masses [kg] and (height, radius) [m] of the cylinders whose
#: inertia Kinova's kinova-ros description uses (kinova_inertial.xacro); link 7 holds the hand
#: (0.727 kg) and its six finger links (0.01 kg each).
JACO2_MASSES = (0.7477, 0.8447, 0.8447, 0.6763, 0.463, 0.463, 0.787)
JACO2_CYLINDERS = (
    (0.14, 0.04),
    (0.18, 0.03),
    (0.18, 0.03),
    (0.15, 0.03),
    (0.10, 0.02),
    (0.10, 0.02),
    (0.03, 0.04),
)


def jaco2_7dof_spherical() -> Arm:
    """Kinova Jaco2 7-DOF with spherical wrist, exactly the DH table of thesis Table 5.1.

    Rows (a [m], alpha, d [m], theta offset): (0, 90°, 0.2755, 90°), (0, 90°, 0, 0),
    (0, 90°, -0.410, 0), (0, 90°, -0.0098, 180°), (0, 90°, -0.3111, 0), (0, 90°, 0, 0),
    (0, 0, 0.2638, 0). q1, q3, q5, q7 are unrestricted (§5.2). q2, q4, q6 take the limits
    Kinova publishes for the j2s7s300 (47°..313°, 30°..330°, 65°..295° in Kinova's actuator
    angles, whose 180° is the stretched 'candle' pose), shifted to this table, where q = 0 is
    that pose: +-133°, +-150°, +-115°. Velocity limits: 36°/s (0.6283 rad/s, the thesis'
    ||qdot||_max of §4.2.1) for the large actuators 1-4, 48°/s for the small 5-7 (Kinova's
    specification).

    Link inertias: masses from Kinova's own description (kinova-ros, ``kinova_description/urdf/
    kinova_inertial.xacro``, meshes shoulder, arm_half_1, arm_half_2, forearm, wrist_spherical_1,
    wrist_spherical_2, hand_3finger + 3 x 2 finger links of 0.01 kg): 0.7477, 0.8447, 0.8447,
    0.6763, 0.463, 0.463, 0.787 kg (4.83 kg in all), and the rotational inertias of the solid
    cylinders that file uses (heights 0.14, 0.18, 0.18, 0.15, 0.10, 0.10, 0.03 m; radii 0.04,
    0.03, 0.03, 0.03, 0.02, 0.02, 0.04 m). Estimated here: where each centre of mass sits (the
    middle of the link's DH segment, the URDF's link frames differ from Table 5.1's) and the
    cylinder axis (along the segment; along z_i where the segment is empty).
    """
    rows = [
        (0.0, 90 * _DEG, 0.2755, 90 * _DEG),
        (0.0, 90 * _DEG, 0.0, 0.0),
        (0.0, 90 * _DEG, -0.410, 0.0),
        (0.0, 90 * _DEG, -0.0098, 180 * _DEG),
        (0.0, 90 * _DEG, -0.3111, 0.0),
        (0.0, 90 * _DEG, 0.0, 0.0),
        (0.0, 0.0, 0.2638, 0.0),
    ]
    limits = [
        None,
        (-133 * _DEG, 133 * _DEG),
        None,
        (-150 * _DEG, 150 * _DEG),
        None,
        (-115 * _DEG, 115 * _DEG),
        None,
    ]
    velocity = [36 * _DEG] * 4 + [48 * _DEG] * 3
    links = _cylinder_links(rows, JACO2_MASSES, JACO2_CYLINDERS)
    return Arm.from_dh(rows, limits, velocity, links=links, name="jaco2_7dof_spherical")


def jaco2_7dof_curved() -> Arm:
    """Kinova Jaco2 7-DOF, first version: non-spherical ("curved") wrist, Kinova's j2n7s300.

    The thesis' §4.2 arm; it gives no table. Kinova publishes the classic DH table of the
    6-DOF curved-wrist Jaco2 (j2n6: D1 = 0.2755, D2 = 0.41, D3 = 0.2073, D4 = D5 = 0.0741,
    D6 = 0.160, e2 = 0.0098 m, wrist angle 60°; kinova-ros, kinova_driver/src/
    kinova_arm_kinematics.cpp, "parameters stored in DSP chip") and the j2n7s300 geometry
    (kinova-ros, kinova_description/urdf/j2n7s300.xacro): the j2n6 arm with a roll joint in
    the middle of the upper arm, split 0.205 + 0.205 m as in the j2s7s300. So rows 1-4 are
    those of the j2s7s300 (thesis Table 5.1) and rows 5-7 the j2n6 wrist, with
    aa = 30°, d4b = D3 + D4 sin(aa)/sin(2aa), d5b = (D4 + D5) sin(aa)/sin(2aa),
    d6b = D5 sin(aa)/sin(2aa) + D6 (Kinova's formulas): (0, 60°, -d4b, 0), (0, 60°, -d5b, 180°),
    (0, 0, -d6b, 0). q = 0 is the stretched 'candle' pose (the 180° on row 6 aligns the hand
    with the forearm). Checked against the URDF: consecutive axes intersect with the same
    twists (90° x 4, 60° x 2) and the reach from the shoulder is 0.911 m (URDF 0.913 m; it has
    e2 = 0.0114 m and a 1.6 mm shoulder offset that the DSP table omits).
    Limits: q2 +-133°, q4 +-150° about the candle pose (Kinova's 47°..313°, 30°..330°); the
    others continuous as in the URDF; velocity 36°/s (0.6283 rad/s) for joints 1-4, 48°/s for
    5-7, as for the spherical version.
    """
    aa = 30 * _DEG
    ratio = np.sin(aa) / np.sin(2 * aa)
    d3, d4, d5, d6 = 0.2073, 0.0741, 0.0741, 0.160
    rows = [
        (0.0, 90 * _DEG, 0.2755, 90 * _DEG),
        (0.0, 90 * _DEG, 0.0, 0.0),
        (0.0, 90 * _DEG, -0.410, 0.0),
        (0.0, 90 * _DEG, -0.0098, 180 * _DEG),
        (0.0, 2 * aa, -(d3 + ratio * d4), 0.0),
        (0.0, 2 * aa, -ratio * (d4 + d5), 180 * _DEG),
        (0.0, 0.0, -(ratio * d5 + d6), 0.0),
    ]
    limits = [None, (-133 * _DEG, 133 * _DEG), None, (-150 * _DEG, 150 * _DEG), None, None, None]
    velocity = [36 * _DEG] * 4 + [48 * _DEG] * 3
    masses = [0.75, 0.99, 0.68, 0.46, 0.46, 0.46, 0.60]
    return Arm.from_dh(rows, limits, velocity, links=_links(rows, masses), name="jaco2_7dof_curved")


def intervention_6dof() -> Arm:
    """A 6-DOF anthropomorphic intervention arm with spherical wrist.

    The DexROV arm's table is not published; this is the anthropomorphic arm with spherical
    wrist of Siciliano, Sciavicco, Villani, Oriolo, *Robotics* (Springer 2009), Table 2.1 +
    Table 2.5 layout, sized like a work-class ROV arm (shoulder-elbow 0.60 m, elbow-wrist
    0.50 m, wrist-tool 0.15 m; reach ≈ 1.25 m). Limits are typical hydraulic-arm ranges.
    """
    rows = [
        (0.0, 90 * _DEG, 0.0, 0.0),
        (0.60, 0.0, 0.0, 0.0),
        (0.0, 90 * _DEG, 0.0, 0.0),
        (0.0, -90 * _DEG, 0.50, 0.0),
        (0.0, 90 * _DEG, 0.0, 0.0),
        (0.0, 0.0, 0.15, 0.0),
    ]
    limits = [
        (-170 * _DEG, 170 * _DEG),
        (-100 * _DEG, 100 * _DEG),
        (-150 * _DEG, 150 * _DEG),
        (-180 * _DEG, 180 * _DEG),
        (-120 * _DEG, 120 * _DEG),
        None,
    ]
    velocity = [0.5, 0.5, 0.5, 1.0, 1.0, 1.5]
    masses = [6.0, 8.0, 4.0, 3.0, 2.0, 1.0]
    return Arm.from_dh(rows, limits, velocity, links=_links(rows, masses), name="intervention_6dof")


def kinova_gen3_7dof() -> Arm:
    """A 7-DOF arm of the kind used on UVMSs: Kinova Gen3 7-DOF, classic DH table of the
    Kinova Gen3 user guide (alpha = 90° on joints 1-6 and 180° on 7; d = -0.2848, -0.0118,
    -0.4208, -0.0128, -0.3143, 0, -0.1674 m; theta offsets 0, 180°, ..., 180°). Limits
    q2 +-128.9°, q4 +-147.8°, q6 +-120.3° (others continuous); 1.39 rad/s large actuators,
    1.22 rad/s small ones (the guide's figures, rounded).
    """
    d = [-0.2848, -0.0118, -0.4208, -0.0128, -0.3143, 0.0, -0.1674]
    alphas = [90 * _DEG] * 6 + [180 * _DEG]
    offsets = [0.0] + [180 * _DEG] * 6
    rows = [(0.0, alpha, di, off) for alpha, di, off in zip(alphas, d, offsets)]
    limits = [
        None,
        (-128.9 * _DEG, 128.9 * _DEG),
        None,
        (-147.8 * _DEG, 147.8 * _DEG),
        None,
        (-120.3 * _DEG, 120.3 * _DEG),
        None,
    ]
    velocity = [1.39] * 4 + [1.22] * 3
    masses = [1.38, 1.16, 1.16, 0.93, 0.68, 0.68, 0.50]
    return Arm.from_dh(rows, limits, velocity, links=_links(rows, masses), name="kinova_gen3_7dof")


def _links(rows, masses) -> list[LinkInertia]:
    """Each link a slender cylinder (radius 4 cm) along its DH segment, centre at the midpoint."""
    links = []
    for (a, alpha, d, offset), mass in zip(rows, masses):
        row = dh_transform(a, alpha, d, offset)
        # the segment joins the origin of frame i-1 to that of frame i; expressed in frame i
        start_i = row.inverse().translation
        length = float(np.linalg.norm(start_i))
        inertia = mass * np.diag([0.5 * 0.04**2 + length**2 / 12] * 2 + [0.5 * 0.04**2])
        links.append(LinkInertia(mass, 0.5 * start_i, inertia))
    return links


def _cylinder_links(rows, masses, cylinders) -> list[LinkInertia]:
    """Solid cylinders (height h, radius r) with their axis along the link's DH segment (along
    z_i when the segment is empty), centre of mass at the segment's midpoint, in DH frame i."""
    links = []
    for (a, alpha, d, offset), mass, (height, radius) in zip(rows, masses, cylinders):
        start_i = dh_transform(a, alpha, d, offset).inverse().translation
        length = float(np.linalg.norm(start_i))
        axis = start_i / length if length > 1e-9 else np.array([0.0, 0.0, 1.0])
        transverse = mass * (3.0 * radius**2 + height**2) / 12.0
        inertia = transverse * np.eye(3) + (0.5 * mass * radius**2 - transverse) * np.outer(axis, axis)
        links.append(LinkInertia(mass, 0.5 * start_i, inertia))
    return links


def trident_arm_7dof(total_mass: float = 6.26) -> Arm:
    """A 7-DOF arm standing in for the TRIDENT arm of thesis §3.3.2 (its ref. [68]), whose
    kinematic and inertial tables are not published.

    The vehicle of TRIDENT was Girona 500 (98 kg dry, ``robots.girona500``); §3.3.2 puts the arm
    at 6% of the system's dry weight, so m_arm = 0.06 / 0.94 x 98 kg = 6.26 kg (the default).
    Geometry (estimated): the anthropomorphic 7-DOF layout of the Jaco2 (Table 5.1: alternating
    90° twists, spherical wrist), scaled to a 1.0 m reach: shoulder 0.20 m, upper arm 0.45 m,
    forearm 0.35 m, wrist-tool 0.12 m. Masses (estimated) split as 22, 20, 18, 14, 10, 8, 8 % of
    ``total_mass``, each link a solid cylinder of radius 5 cm (links 1-4) or 4 cm (5-7) along
    its segment. Joint limits (estimated, typical of electric underwater arms): q2 +-120°,
    q4 +-140°, q6 +-115°, the others +-170°; velocity 0.6 rad/s (joints 1-4), 1.0 rad/s (5-7).
    """
    rows = [
        (0.0, 90 * _DEG, 0.20, 90 * _DEG),
        (0.0, 90 * _DEG, 0.0, 0.0),
        (0.0, 90 * _DEG, -0.45, 0.0),
        (0.0, 90 * _DEG, 0.0, 180 * _DEG),
        (0.0, 90 * _DEG, -0.35, 0.0),
        (0.0, 90 * _DEG, 0.0, 0.0),
        (0.0, 0.0, 0.12, 0.0),
    ]
    wide = (-170 * _DEG, 170 * _DEG)
    limits = [
        wide,
        (-120 * _DEG, 120 * _DEG),
        wide,
        (-140 * _DEG, 140 * _DEG),
        wide,
        (-115 * _DEG, 115 * _DEG),
        wide,
    ]
    velocity = [0.6] * 4 + [1.0] * 3
    fractions = np.array([0.22, 0.20, 0.18, 0.14, 0.10, 0.08, 0.08])
    masses = total_mass * fractions
    heights = [0.20, 0.10, 0.45, 0.10, 0.35, 0.08, 0.12]
    radii = [0.05] * 4 + [0.04] * 3
    links = _cylinder_links(rows, masses, list(zip(heights, radii)))
    return Arm.from_dh(rows, limits, velocity, links=links, name="trident_arm_7dof")


def jaco2_j2s7s300_urdf() -> Arm:
    """Kinova Jaco2 7-DOF spherical wrist with 3 fingers, Kinova's own URDF (kinova-ros
    j2s7s300, BSD-3-Clause; meshes replaced by primitives, see robots/data/PROVENANCE.md).

    The six finger joints are locked (open, 0 rad); ``ee`` is ``j2s7s300_end_effector``, the
    tool frame, not a fingertip. Joints 1, 3, 5, 7 are continuous; 2, 4, 6 keep Kinova's
    actuator angles (47°..313°, 30°..330°, 65°..295°), so q = 0 is outside them: use
    ``JACO2_URDF_HOME``.
    """
    fingers = [f"j2s7s300_joint_finger_{i}" for i in (1, 2, 3)]
    fingers += [f"j2s7s300_joint_finger_tip_{i}" for i in (1, 2, 3)]
    return Arm.from_urdf(
        DATA / "j2s7s300.urdf", ee_frame="j2s7s300_end_effector", lock=fingers, name="jaco2_j2s7s300"
    )


#: A joint configuration of the URDF Jaco2 within its limits [rad] (Kinova's "home" pose).
JACO2_URDF_HOME = (4.71, 2.84, 0.0, 0.75, 4.62, 4.48, 4.88)


def kinova_gen3_7dof_urdf() -> Arm:
    """Kinova Gen3 7-DOF (no vision module), Kinova's URDF (ros_kortex, BSD-3-Clause; meshes
    replaced by primitives). ``ee`` is ``end_effector_link``; joints 1, 3, 5, 7 continuous."""
    return Arm.from_urdf(DATA / "gen3_7dof.urdf", ee_frame="end_effector_link", name="kinova_gen3_7dof_urdf")


def oberon7_urdf() -> Arm:
    """The Oberon7 underwater arm (6 joints, parallel gripper) of uuv_simulator's
    uuv_manipulators (Apache-2.0), the arm of its RexROV. The four gripper joints are locked
    (closed, 0); ``ee`` is the gripper base ``oberon7_end_effector``; the wrist roll is
    continuous. The Reach Bravo 7 / Alpha 5 URDFs are not shipped: Reach Robotics' licence
    forbids redistributing them (robots/data/PROVENANCE.md); load your own copy with
    ``Arm.from_urdf(path, ee_frame=..., lock=[...])``.
    """
    gripper = ["oberon7_finger_left_joint", "oberon7_finger_tip_left_joint"]
    gripper += ["oberon7_finger_right_joint", "oberon7_finger_tip_right_joint"]
    return Arm.from_urdf(DATA / "oberon7.urdf", ee_frame="oberon7_end_effector", lock=gripper, name="oberon7")


#: The arms shipped as URDF files, by short name (``compare-solvers --robot NAME``, examples).
SHIPPED_URDF_ARMS: dict[str, Callable[[], Arm]] = {
    "jaco2": jaco2_j2s7s300_urdf,
    "gen3": kinova_gen3_7dof_urdf,
    "oberon7": oberon7_urdf,
}


def shipped_arm(name: str) -> Arm:
    """A shipped URDF arm by short name (see :data:`SHIPPED_URDF_ARMS`)."""
    try:
        return SHIPPED_URDF_ARMS[name]()
    except KeyError:
        raise TaskqpError(f"unknown arm {name!r}; shipped arms: {sorted(SHIPPED_URDF_ARMS)}") from None


def from_robot_descriptions(description: str, **kwargs) -> Arm:
    """An arm from the optional ``robot_descriptions`` package (``pip install 'taskqp[descriptions]'``).

    ``description`` is a module name of robot_descriptions (e.g. "gen3_description"); keyword
    arguments go to :meth:`Arm.from_urdf` (``ee_frame``, ``lock``). robot_descriptions clones the
    model's repository on first use into ``$ROBOT_DESCRIPTIONS_CACHE`` (default
    ``~/.cache/robot_descriptions``): offline, fill that cache once on a connected machine and
    copy it over (docs/robots.md).
    """
    try:
        module = importlib.import_module(f"robot_descriptions.{description}")
    except ImportError as err:
        raise TaskqpError(
            f"robot_descriptions.{description} is not available ({err}); pip install 'taskqp[descriptions]' "
            "and check the name against robot_descriptions' list"
        ) from err
    path = getattr(module, "URDF_PATH", None)
    if path is None:
        raise TaskqpError(f"robot_descriptions.{description} has no URDF_PATH (an MJCF-only model?)")
    return Arm.from_urdf(path, **kwargs)
