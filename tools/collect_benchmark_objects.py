"""Collect the benchmark's third-party meshes from the installed packages.

    make collect-objects      (installs the source packages in .venv-collect, runs this)

Copies each file byte for byte into drake_holegrasp/objects/benchmark/meshes/, computes
its genus independently of our loop extractor (the homology of a voxelised solid,
objects/voxel_topology.py; the Euler characteristic too for a closed mesh) and writes manifest.json.
pybullet's procedural ``random_urdfs`` fill at most 10 places: taken in numeric order,
kept when the voxel solid has a loop and our own extractor (defaults) finds a hole a
finger fits, until 10 are kept.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import importlib.util
import json
import re
import shutil
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))  # for mjcf_compose

from drake_holegrasp.objects.caging_set import (
    BENCHMARK_DIR,
    MANIFEST,
    BenchmarkSource,
    file_sha256,
    load_mesh_file,
)

MW = "assets/objects/meshes/"
KITCHEN = "envs/assets/kitchen_franka/kitchen_assets/meshes/"
KITCHEN_ITEMS = "envs/assets/kitchen_franka/kitchen_assets/item_assets/"
METRES = "the package models its scenes in metres; used at that size"
MM = "an STL in millimetres (the printed part's real size)"
RS = "models/assets/objects/"
LICENCES = {"metaworld": "MIT", "pybullet": "zlib", "gymnasium-robotics": "MIT",
            "robosuite": "MIT"}
#: Files under another licence than their package's.
FILE_LICENCES = {"bicycle/": "CC-BY-SA-3.0 (Functional Bicycle by thomasgivan, Thingiverse "
                             "309158; see pybullet_data/bicycle/LICENSE.txt)"}

SOURCES = (
    BenchmarkSource("drawer_handle_mw", "metaworld", "metaworld", MW + "drawer/drawerhandle.stl",
                    1.0, METRES, "drawer pull"),
    BenchmarkSource("window_frame_mw", "metaworld", "metaworld", MW + "window/window_frame.stl",
                    1.0, METRES, "window frame"),
    BenchmarkSource("window_sash_a_mw", "metaworld", "metaworld",
                    MW + "window/windowa_frame.stl", 1.0, METRES, "pair of window sashes"),
    BenchmarkSource("window_sash_b_mw", "metaworld", "metaworld",
                    MW + "window/windowb_frame.stl", 1.0, METRES, "pair of window sashes"),
    BenchmarkSource("soccer_goal_mw", "metaworld", "metaworld", MW + "soccer/soccer_frame.stl",
                    1.0, METRES, "goal frame"),
    BenchmarkSource("hockey_goal_rim_mw", "metaworld", "metaworld", MW + "puck/goal_rim.stl",
                    1.0, METRES, "goal rim"),
    BenchmarkSource("hoop_mw", "metaworld", "metaworld", MW + "basketball/hoop.stl", 1.0,
                    METRES, "basketball hoop"),
    BenchmarkSource("peg_ring_mw", "metaworld", "metaworld",
                    MW + "assembly_peg/assembly_peg_ring.stl", 1.0, METRES, "ring"),
    BenchmarkSource("button_ring_mw", "metaworld", "metaworld", MW + "buttonbox/buttonring.stl",
                    1.0, METRES, "ring"),
    BenchmarkSource("stop_button_rim_mw", "metaworld", "metaworld",
                    MW + "buttonbox/stopbuttonrim.stl", 1.0, METRES, "ring"),
    BenchmarkSource("peg_block_mw", "metaworld", "metaworld", MW + "peg_block/block_inner.stl",
                    1.0, METRES, "block with a through hole"),
    BenchmarkSource("plug_wall_mw", "metaworld", "metaworld", MW + "plug/plug_wall.stl", 1.0,
                    METRES, "wall plate with a socket hole"),
    BenchmarkSource("table_hole_mw", "metaworld", "metaworld", MW + "table/table_hole.stl",
                    1.0, METRES, "table top with a hole"),
    BenchmarkSource("mug_pb", "pybullet_data", "pybullet", "objects/mug.obj", 1.0,
                    "no units stated; at 1.0 it is a 12 cm mug, a real mug's size", "mug"),
    BenchmarkSource("torus_pb", "pybullet_data", "pybullet", "torus/torus_textured.obj", 0.15,
                    "no real size (1.5 m across as shipped); 0.15 makes a 22.5 cm ring, "
                    "the size of a hoop a hand grasps", "torus"),
    BenchmarkSource("ring_gear_pb", "pybullet_data", "pybullet", "differential/diff_ring.stl",
                    0.001, MM, "ring gear"),
    BenchmarkSource("diff_stand_pb", "pybullet_data", "pybullet",
                    "differential/diff_stand.stl", 0.001, MM, "stand with holes"),
    BenchmarkSource("shape_sorter_pb", "pybullet_data", "pybullet", "toys/shape_sorter.obj",
                    1.0, "no units stated; used as shipped (a 40 cm box)", "box with holes"),
    BenchmarkSource("bike_frame_pb", "pybullet_data", "pybullet", "bicycle/files/frame_scaled.stl",
                    1.0, "used unscaled by pybullet's bike.urdf (a 1.5 m bicycle)",
                    "bicycle frame"),
    BenchmarkSource("bike_handlebar_pb", "pybullet_data", "pybullet",
                    "bicycle/files/handlebar_scaled.stl", 1.0,
                    "used unscaled by pybullet's bike.urdf", "handlebar"),
    BenchmarkSource("bike_wheel_pb", "pybullet_data", "pybullet",
                    "bicycle/files/wheel_scaled.stl", 1.0,
                    "used unscaled by pybullet's bike.urdf", "spoked wheel"),
    BenchmarkSource("racecar_chassis_pb", "pybullet_data", "pybullet",
                    "racecar/meshes/chassis_differential.STL", 1.0,
                    "used unscaled by pybullet's racecar_differential.urdf", "chassis"),
    BenchmarkSource("round_nut_rs", "robosuite", "robosuite", RS + "round-nut.xml", 1.0,
                    METRES, "nut with a handle", compose="all"),
    BenchmarkSource("square_nut_rs", "robosuite", "robosuite", RS + "square-nut.xml", 1.0,
                    METRES, "nut with a handle", compose="all"),
    BenchmarkSource("plate_with_hole_rs", "robosuite", "robosuite",
                    RS + "plate-with-hole.xml", 1.0, METRES, "plate with a hole",
                    compose="all"),
    BenchmarkSource("kettle_gr", "gymnasium_robotics", "gymnasium-robotics",
                    KITCHEN_ITEMS + "kettle_chain.xml",
                    1.0, METRES + " (its collision model: box, spout and handle)", "kettle",
                    compose="kettle_collision"),
    BenchmarkSource("hinge_door_gr", "gymnasium_robotics", "gymnasium-robotics",
                    KITCHEN_ITEMS + "hingecabinet_chain.xml", 1.0,
                    METRES + " (its collision model)", "cabinet door with a bar handle",
                    compose="hinge_collision/hingeleftdoor"),
    BenchmarkSource("slide_door_gr", "gymnasium_robotics", "gymnasium-robotics",
                    KITCHEN_ITEMS + "slidecabinet_chain.xml", 1.0,
                    METRES + " (its collision model)", "sliding door with a bar handle",
                    compose="slide_collision/slidelink"),
    BenchmarkSource("countertop_gr", "gymnasium_robotics", "gymnasium-robotics",
                    KITCHEN + "countertop.stl", 1.0, METRES, "counter top with a sink hole"),
    BenchmarkSource("stove_rim_gr", "gymnasium_robotics", "gymnasium-robotics",
                    KITCHEN + "stoverim.stl", 1.0, METRES, "burner rim"),
    BenchmarkSource("microwave_door_gr", "gymnasium_robotics", "gymnasium-robotics",
                    KITCHEN + "microdoor.stl", 1.0, METRES, "door with a window"),
)
MAX_PROCEDURAL = 10


def package_root(package: str, dist: str) -> Path:
    spec = importlib.util.find_spec(package)
    if spec is None or not spec.submodule_search_locations:
        sys.exit(f"{dist} is not installed: run `make collect-objects` (it installs the "
                 f"source packages in .venv-collect)")
    return Path(list(spec.submodule_search_locations)[0])


def voxel_betti(mesh, voxels_across: int = 64) -> tuple[int, int, int]:
    """Betti numbers of the mesh's voxel solid (surface voxels and what they enclose):
    independent of our Delaunay complexes and loop search (objects.voxel_topology, checked
    against gudhi's cubical homology in its tests)."""
    from drake_holegrasp.objects.voxel_topology import cubical_betti, voxel_solid

    return cubical_betti(voxel_solid(mesh, float(np.max(mesh.extents)) / voxels_across))


def euler_genus(mesh) -> int | None:
    """sum of genera from chi = 2 (components) - 2 g, for a closed mesh; None otherwise."""
    if not mesh.is_watertight:
        return None
    parts = mesh.split(only_watertight=False)
    return int((2 * len(parts) - mesh.euler_number) // 2)


def _entry(src: BenchmarkSource, file: Path, out_dir: Path) -> dict:
    target = out_dir / "meshes" / f"{src.name}{'.stl' if src.compose else file.suffix.lower()}"
    target.parent.mkdir(parents=True, exist_ok=True)
    if src.compose:
        from mjcf_compose import compose

        geom_class, _, body = src.compose.partition("/")
        compose(file, None if geom_class == "all" else geom_class, body or None).export(target)
    else:
        shutil.copyfile(file, target)
    sha = file_sha256(target)
    licence = next((v for k, v in FILE_LICENCES.items() if src.path.startswith(k)),
                   LICENCES[src.dist])
    doc = {"name": src.name, "package": src.package, "dist": src.dist,
           "version": importlib.metadata.version(src.dist), "path": src.path,
           "licence": licence, "sha256": sha, "composed": bool(src.compose),
           "source_sha256": file_sha256(file),
           "file": str(target.relative_to(out_dir)), "scale": src.scale, "why": src.why,
           "kind": src.kind, "procedural": src.procedural, "genus_voxel": 0,
           "components": 0, "genus_euler": None, "extents_m": [0.0, 0.0, 0.0]}
    mesh = load_mesh_file(target, src.scale)
    b0, b1, _ = voxel_betti(mesh)
    doc.update(genus_voxel=int(b1), components=int(b0), genus_euler=euler_genus(mesh),
               extents_m=[round(float(x), 4) for x in mesh.extents])
    return doc


def _procedural(root: Path, out_dir: Path, limit: int) -> list[dict]:
    """pybullet's random_urdfs in numeric order, screened (see the module's docstring)."""
    kept: list[dict] = []
    if limit <= 0:
        return kept
    for folder in sorted((root / "random_urdfs").iterdir()):
        urdf = folder / f"{folder.name}.urdf"
        match = re.search(r'scale="([0-9.]+)', urdf.read_text()) if urdf.is_file() else None
        if match is None:
            continue
        src = BenchmarkSource(f"random_{folder.name}_pb", "pybullet_data", "pybullet",
                              f"random_urdfs/{folder.name}/{folder.name}.obj",
                              float(match.group(1)), "the scale its URDF gives",
                              "procedural shape", procedural=True)
        try:
            doc = _entry(src, root / src.path, out_dir)
        except Exception as exc:  # noqa: BLE001  (an unreadable shape is skipped)
            print(f"  {src.name}: skipped ({exc})", flush=True)
            (out_dir / "meshes" / f"{src.name}.obj").unlink(missing_ok=True)
            continue
        if doc["genus_voxel"] < 1 or not _finger_fits(out_dir / doc["file"], src.scale):
            (out_dir / doc["file"]).unlink()
            continue
        print(f"  {src.name}: kept (voxel genus {doc['genus_voxel']})", flush=True)
        kept.append(doc)
        if len(kept) == limit:
            break
    return kept


def _finger_fits(path: Path, scale: float) -> bool:
    """Whether Procedure 1's planning at defaults accepts a loop of the shape's cloud."""
    from drake_holegrasp.objects.sampling import sample_surface
    from drake_holegrasp.procedure1 import Procedure1Config, plan_procedure1

    points = sample_surface(load_mesh_file(path, scale), 2100, 0.003, 0)
    return any(v.accepted for v in plan_procedure1(points, Procedure1Config()).verdicts)


BICYCLE_NOTICE = (
    "pybullet's bicycle files carry their own licence: Functional Bicycle "
    "(http://www.thingiverse.com/thing:309158) by thomasgivan, licensed under Creative "
    "Commons Attribution-ShareAlike 3.0 (http://creativecommons.org/licenses/by-sa/3.0/), "
    "as pybullet_data/bicycle/LICENSE.txt says; the copies here are under the same licence.")


def write_licences(out_dir: Path, dists: list[str]) -> None:
    """LICENSES.md: each source package's licence text, from its installed metadata."""
    lines = ["# Licences of the benchmark's object files", "",
             "Each file in meshes/ is copied from (or, where manifest.json says `composed`, "
             "made from the MJCF primitives of) a file of the package manifest.json names, "
             "under that package's licence below. " + BICYCLE_NOTICE, ""]
    for dist in dists:
        d = importlib.metadata.distribution(dist)
        texts = [Path(d.locate_file(f)) for f in d.files or []
                 if "licen" in f.name.lower() or "copying" in f.name.lower()]
        text = next((p.read_text(errors="replace").strip() for p in texts
                     if p.is_file() and p.stat().st_size < 40000), "")
        lines += [f"## {dist} {d.version}", "", f"Licence: {LICENCES[dist]}", "",
                  "```", text, "```", ""]
    (out_dir / "LICENSES.md").write_text("\n".join(lines) + "\n")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=BENCHMARK_DIR)
    parser.add_argument("--procedural", type=int, default=MAX_PROCEDURAL,
                        help="how many of pybullet's random_urdfs to keep at most (0: none; "
                             "screening all 1000 takes about 45 min)")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    objects = []
    for src in SOURCES:
        doc = _entry(src, package_root(src.package, src.dist) / src.path, args.out)
        print(f"{src.name}: {doc['dist']} {doc['version']} {src.path}, voxel genus "
              f"{doc['genus_voxel']} in {doc['components']} part(s)")
        objects.append(doc)
    objects += _procedural(package_root("pybullet_data", "pybullet"), args.out,
                           args.procedural)
    write_licences(args.out, sorted({o["dist"] for o in objects}))
    manifest = args.out / MANIFEST.name
    manifest.write_text(json.dumps({"objects": objects}, indent=1) + "\n")
    print(f"{len(objects)} objects from {len({o['dist'] for o in objects})} packages "
          f"-> {manifest}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
