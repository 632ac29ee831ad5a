"""Rewrite a vendor URDF for shipping: meshes become primitive shapes, ROS-only tags go.

Used once per shipped arm (see PROVENANCE.md); kept so the conversion can be repeated.
Kinematics, limits and inertials are copied unchanged. For each link, every ``<visual>`` and
``<collision>`` holding a ``<mesh>`` is dropped; the link keeps the vendor's primitive
collision shapes when it has some, otherwise it gets a cylinder of ``radius`` [m] from its
origin to each child joint plus a sphere at its origin. The visuals are the collision shapes.
``<transmission>`` and ``<gazebo>`` elements are removed, and so are the joints named by
``drop`` (with their parent link when nothing else hangs from it). ``rename`` maps name prefixes
(e.g. "/" -> "oberon7_") in link and joint names.

Run: ``python robots/data/simplify_urdf.py SOURCE.urdf OUT.urdf --radius 0.04 [--rename /=oberon7_]``.
"""

from __future__ import annotations

import argparse
import copy
import xml.etree.ElementTree as ET

import numpy as np


def _rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _segment_rpy(direction: np.ndarray) -> tuple[float, float, float]:
    """Roll-pitch-yaw turning the z axis onto ``direction`` (a unit vector)."""
    pitch = float(np.arctan2(np.hypot(direction[0], direction[1]), direction[2]))
    yaw = float(np.arctan2(direction[1], direction[0]))
    return 0.0, pitch, yaw


def _element(tag: str, geometry: ET.Element, xyz, rpy, material: str | None) -> ET.Element:
    node = ET.Element(tag)
    ET.SubElement(
        node, "origin", xyz=" ".join(f"{v:.6g}" for v in xyz), rpy=" ".join(f"{v:.6g}" for v in rpy)
    )
    holder = ET.SubElement(node, "geometry")
    holder.append(copy.deepcopy(geometry))
    if material is not None and tag == "visual":
        ET.SubElement(node, "material", name=material)
    return node


def _floats(text: str | None, default: str = "0 0 0") -> np.ndarray:
    return np.array([float(v) for v in (text or default).split()])


def simplify(root: ET.Element, radius: float, rename: dict[str, str], material: str, drop=()) -> None:
    for joint in [j for j in root.findall("joint") if j.get("name") in drop]:
        root.remove(joint)  # and its parent link, when nothing else hangs from it
        parent = joint.find("parent").get("link")
        if not any(j.find("parent").get("link") == parent for j in root.findall("joint")):
            for link in root.findall(f"link[@name='{parent}']"):
                root.remove(link)
    for tag in ("transmission", "gazebo"):
        for node in root.findall(tag):
            root.remove(node)
    for node in root.iter():
        for attribute in ("name", "link", "joint"):
            value = node.get(attribute)
            if value is None or node.tag in ("material", "color", "mesh"):
                continue
            for old, new in rename.items():
                if value.startswith(old):
                    node.set(attribute, new + value[len(old) :])
    if root.find(f"material[@name='{material}']") is None:
        grey = ET.Element("material", name=material)
        ET.SubElement(grey, "color", rgba="0.55 0.57 0.6 1")
        root.insert(0, grey)
    children: dict[str, list[np.ndarray]] = {}
    for joint in root.findall("joint"):
        origin = joint.find("origin")
        xyz = _floats(origin.get("xyz") if origin is not None else None)
        children.setdefault(joint.find("parent").get("link"), []).append(xyz)
    for link in root.findall("link"):
        name = link.get("name")
        for tag in ("visual", "collision"):
            for node in link.findall(tag):
                if node.find("geometry/mesh") is not None:
                    link.remove(node)
        for node in link.findall("visual"):
            link.remove(node)
        shapes = link.findall("collision")
        if not shapes:
            if link.find("inertial") is None and name not in children:
                continue  # a bare frame (world, tool frames): no body to draw
            r = radius * (0.3 if "finger" in name else 1.0)
            sphere = ET.Element("sphere", radius=f"{r:.6g}")
            link.append(_element("collision", sphere, (0, 0, 0), (0, 0, 0), None))
            for offset in children.get(name, []):
                length = float(np.linalg.norm(offset))
                if length < 1e-6:
                    continue
                cylinder = ET.Element("cylinder", radius=f"{r:.6g}", length=f"{length:.6g}")
                link.append(
                    _element("collision", cylinder, 0.5 * offset, _segment_rpy(offset / length), None)
                )
            shapes = link.findall("collision")
        for shape in shapes:
            visual = copy.deepcopy(shape)
            visual.tag = "visual"
            ET.SubElement(visual, "material", name=material)
            link.append(visual)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("source")
    parser.add_argument("out")
    parser.add_argument("--radius", type=float, default=0.04)
    parser.add_argument("--rename", action="append", default=[], help="OLD=NEW name prefix")
    parser.add_argument("--drop", action="append", default=[], help="a joint to remove (source name)")
    parser.add_argument("--header", default="", help="a comment put at the top (provenance)")
    args = parser.parse_args(argv)
    tree = ET.parse(args.source)
    rename = dict(item.split("=", 1) for item in args.rename)
    simplify(tree.getroot(), args.radius, rename, "taskqp_grey", args.drop)
    ET.indent(tree, "  ")
    text = ET.tostring(tree.getroot(), encoding="unicode")
    with open(args.out, "w", encoding="utf-8") as out:
        out.write('<?xml version="1.0"?>\n')
        if args.header:
            out.write(f"<!--\n{args.header}\n-->\n")
        out.write(text + "\n")


if __name__ == "__main__":
    main()
