"""Contact between the gripper and the panel/handle: spring-damper normal force, Coulomb friction."""

import numpy as np

from taskqp.interaction import PANEL_CONTACT, ContactParameters, GripperPanelContact, Panel
from taskqp.interaction.contact import friction_forces, normal_forces, sphere_box

PANEL = Panel((1.0, 0.0, 0.5), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0))


def _palm_contact(depth: float) -> tuple[float, float]:
    """|force| and panel penetration with the (open) gripper's pads ``depth`` from the panel."""
    contact = GripperPanelContact(PANEL)
    p, R = PANEL.grasp_pose()
    # well off the handle, pads facing the panel at distance `depth` + radius
    p = p + np.array([0.0, 0.3, 0.0]) + (depth + contact.gripper.pad_radius - 0.02) * PANEL.normal
    result = contact.evaluate(p, R, np.zeros(6), contact.gripper.open_width)
    return float(np.linalg.norm(result.force)), result.panel_penetration


def test_force_is_zero_out_of_contact():
    """Pads 1 mm to 10 cm off the panel, away from the handle: no force at all."""
    for gap in (0.001, 0.01, 0.1):
        force, penetration = _palm_contact(gap)
        assert force == 0.0 and penetration < 0.0


def test_force_grows_with_penetration():
    """Static force = 4 pads x k x depth, strictly increasing with the depth."""
    depths = np.array([0.0005, 0.001, 0.002, 0.004])
    forces = np.array([_palm_contact(-d)[0] for d in depths])
    assert np.all(np.diff(forces) > 0)
    np.testing.assert_allclose(forces, 4 * PANEL_CONTACT.stiffness * depths, rtol=1e-9)


def test_normal_force_never_pulls():
    """A contact separating fast gives zero force (no adhesion), not a negative one."""
    magnitude = normal_forces(
        np.array([0.001]), np.array([[0.0, 0.0, 1.0]]), np.array([[0.0, 0.0, 1.0]]), PANEL_CONTACT
    )
    assert magnitude[0] == 0.0


def test_friction_sticks_then_slides_at_the_coulomb_limit():
    """Below mu f_n the tangential force is k_t s; beyond, it is capped at mu f_n and the anchor follows."""
    law = ContactParameters(stiffness=1e3, damping=0.0, friction=0.5, tangential_stiffness=1e3)
    normal = np.array([[0.0, 0.0, 1.0]])
    anchors = np.full((1, 3), np.nan)
    _, anchors = friction_forces(np.zeros((1, 3)), normal, np.array([10.0]), anchors, law)
    small, anchors = friction_forces(np.array([[0.002, 0.0, 0.0]]), normal, np.array([10.0]), anchors, law)
    np.testing.assert_allclose(small[0], [-2.0, 0.0, 0.0])
    large, anchors = friction_forces(np.array([[0.05, 0.0, 0.0]]), normal, np.array([10.0]), anchors, law)
    np.testing.assert_allclose(large[0], [-5.0, 0.0, 0.0])
    np.testing.assert_allclose(anchors[0], [0.045, 0.0, 0.0])


def test_sphere_box_matches_a_brute_force_distance():
    """Penetration of spheres outside a rotated box equals radius minus the sampled surface distance."""
    rng = np.random.default_rng(3)
    R = PANEL.handle_axes(0.7)
    centre, half = PANEL.handle_centre(), PANEL.half_extents
    grid = np.stack(np.meshgrid(*[np.linspace(-h, h, 41) for h in half], indexing="ij"), -1).reshape(-1, 3)
    box_points = centre + grid @ R.T
    centres = centre + rng.uniform(-0.1, 0.1, size=(20, 3))
    penetration, _, _ = sphere_box(centres, np.full(20, 0.01), centre, R, half)
    for c, pen in zip(centres, penetration):
        local = R.T @ (c - centre)
        if np.all(np.abs(local) <= half):
            continue
        nearest = np.min(np.linalg.norm(box_points - c, axis=1))
        assert abs((0.01 - nearest) - pen) < 2e-3


def test_pushing_the_handle_side_turns_the_valve_axis_torque_sign():
    """A pad pressing the handle's +v face away from the axis gives the right-handed torque about the normal."""
    contact = GripperPanelContact(PANEL)
    p, R = PANEL.grasp_pose()
    # the whole gripper shifted along +v (= -y_ee) so the -y_ee pads press the handle's +v face
    result = contact.evaluate(p - 0.002 * R[:, 1], R, np.zeros(6), 0.044)
    assert result.handle_penetration > 0
    # a pure sideways push at the handle centre gives (almost) no torque about the axis
    assert abs(result.valve_torque) < 1e-9
    rotated = contact.evaluate(
        p,
        R @ np.array([[np.cos(0.02), -np.sin(0.02), 0], [np.sin(0.02), np.cos(0.02), 0], [0, 0, 1]]),
        np.zeros(6),
        0.044,
    )
    # the gripper turned about its z (= -normal) by +0.02 rad pushes the handle the same way: torque about -normal
    assert rotated.valve_torque < 0.0
