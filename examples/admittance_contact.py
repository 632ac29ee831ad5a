"""An admittance filter (thesis Eq. 4.40-4.41) pressing a gripper onto a panel it was told is 2 cm further.

The requested end-effector pose lies ``depth`` inside the panel; an ideal position-controlled
arm follows the filter's desired pose; the compliant contact pushes back and the filter yields,
settling where the contact force equals the filter's stiffness times its deviation:
F = depth * K k / (K + k), with k the four pads' contact stiffness. Without the filter the
arm would push the full depth: F = k depth. Run: ``python examples/admittance_contact.py``.
"""

from __future__ import annotations

import argparse

import numpy as np

from robots.rotations import rotation_to_quaternion
from taskqp.interaction import PANEL_CONTACT, AdmittanceFilter, GripperPanelContact, Panel

DT = 0.01  # [s]


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--depth", type=float, default=0.02, help="requested penetration [m]")
    parser.add_argument("--duration", type=float, default=4.0, help="simulated time [s]")
    args = parser.parse_args(argv)
    panel = Panel((1.0, 0.0, 0.5), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0))  # vertical, facing -x
    contact = GripperPanelContact(panel)
    stiffness = 300.0  # [N/m] of the filter, translation
    filt = AdmittanceFilter(
        mass=[20, 20, 20, 0.5, 0.5, 0.5],
        damping=[300, 300, 300, 6, 6, 6],
        stiffness=[stiffness] * 3 + [20] * 3,
        dt=DT,
    )
    # away from the handle, pads touching the panel when at the requested pose minus `depth`
    p_touch, R = panel.grasp_pose()
    p_touch = p_touch + np.array([0.0, 0.3, 0.0]) + (contact.gripper.pad_radius - 0.02) * panel.normal
    requested = np.concatenate((p_touch - args.depth * panel.normal, rotation_to_quaternion(R)))
    position, force = requested[:3], np.zeros(3)
    for _ in range(int(args.duration / DT)):
        result = contact.evaluate(position, R, np.zeros(6), contact.gripper.open_width)
        force = result.force
        out = filt.step(requested, np.zeros(6), np.concatenate((result.force, result.torque)))
        position = out.position  # the arm tracks x_d exactly
    k = 4 * PANEL_CONTACT.stiffness
    expected = args.depth * stiffness * k / (stiffness + k)
    unfiltered = k * args.depth
    print(
        f"contact force {np.linalg.norm(force):.2f} N (expected {expected:.2f} N; unfiltered {unfiltered:.1f} N)"
    )
    return {
        "force_N": float(np.linalg.norm(force)),
        "expected_N": expected,
        "without_filter_N": k * args.depth,
    }


if __name__ == "__main__":
    main()
