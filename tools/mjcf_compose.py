"""One closed mesh from the geometric primitives of an MJCF (MuJoCo XML) object.

Some packages model an object not as one mesh but as primitives in MJCF: robosuite's nuts
and plate are unions of boxes, gymnasium-robotics' kettle is a box with capsules for its
handle. ``compose`` reads those geoms as the file places them (nested bodies' ``pos`` and
``quat``; geoms' ``pos`` with ``quat``, ``axisangle`` or ``euler``; ``fromto`` capsules and
cylinders; angles in radians, as both packages compile them) and unites them with
manifold3d. Used by tools/collect_benchmark_objects.py only.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation


def _floats(text: str | None, default) -> np.ndarray:
    return np.asarray(default if text is None else [float(x) for x in text.split()], float)


def _rotation(el) -> np.ndarray:
    """(3, 3) the element's orientation (MuJoCo: quat is w x y z, euler intrinsic xyz)."""
    if el.get("quat") is not None:
        w, x, y, z = _floats(el.get("quat"), None)
        return Rotation.from_quat([x, y, z, w]).as_matrix()
    if el.get("axisangle") is not None:
        a = _floats(el.get("axisangle"), None)
        return Rotation.from_rotvec(a[:3] / np.linalg.norm(a[:3]) * a[3]).as_matrix()
    if el.get("euler") is not None:
        return Rotation.from_euler("XYZ", _floats(el.get("euler"), None)).as_matrix()  # intrinsic
    return np.eye(3)


def _along(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(4, 4) a frame at the midpoint of a-b with its z axis along it."""
    z = (b - a) / np.linalg.norm(b - a)
    X = np.eye(4)
    X[:3, :3] = trimesh.geometry.align_vectors([0, 0, 1], z)[:3, :3]
    X[:3, 3] = (a + b) / 2
    return X


def _geom_mesh(g) -> trimesh.Trimesh:
    kind = g.get("type", "sphere")
    size = _floats(g.get("size"), [0.0])
    X = np.eye(4)
    X[:3, :3] = _rotation(g)
    X[:3, 3] = _floats(g.get("pos"), [0.0, 0.0, 0.0])
    if g.get("fromto") is not None:
        ft = _floats(g.get("fromto"), None)
        X = _along(ft[:3], ft[3:])
        size = np.r_[size[0], np.linalg.norm(ft[3:] - ft[:3]) / 2]
    if kind == "box":
        m = trimesh.creation.box(extents=2 * size)
    elif kind == "capsule":
        m = trimesh.creation.capsule(height=2 * size[1], radius=size[0], count=[24, 24])
    elif kind == "cylinder":
        m = trimesh.creation.cylinder(radius=size[0], height=2 * size[1], sections=32)
    elif kind == "sphere":
        m = trimesh.creation.icosphere(subdivisions=3, radius=size[0])
    else:
        raise ValueError(f"geom type {kind!r} is not composed (primitives only)")
    m.apply_transform(X)
    return m


def compose(xml_path: Path, geom_class: str | None = None,
            body: str | None = None) -> trimesh.Trimesh:
    """The union of every primitive geom under the file's bodies (only those of
    ``geom_class`` if given), in the file's frame; with ``body``, those of that body and
    its children, in that body's frame."""
    root = ET.parse(xml_path).getroot()
    if body is not None:
        found = [el for el in root.iter("body") if el.get("name") == body]
        if not found:
            raise ValueError(f"{xml_path}: no body named {body!r}")
        root = ET.Element("worldbody")
        root.extend(list(found[0]))
    parts: list[trimesh.Trimesh] = []

    def walk(el, X: np.ndarray) -> None:
        for child in el:
            if child.tag == "body":
                B = np.eye(4)
                B[:3, :3] = _rotation(child)
                B[:3, 3] = _floats(child.get("pos"), [0.0, 0.0, 0.0])
                walk(child, X @ B)
            elif child.tag == "geom" and (geom_class is None
                                          or child.get("class") == geom_class):
                m = _geom_mesh(child)
                m.apply_transform(X)
                parts.append(m)

    tops = [root] if body is not None else [
        el for el in root.iter() if el.tag in ("worldbody", "mujocoinclude")]
    for top in tops:
        walk(top, np.eye(4))
    if not parts:
        raise ValueError(f"{xml_path}: no primitive geom found")
    return trimesh.boolean.union(parts, engine="manifold") if len(parts) > 1 else parts[0]
