"""Build the UI's GLB meshes from the device description's dimensions (trimesh).

    python web_assets/make_meshes.py [--device-file device.toml] [--out web_assets/meshes]

The generated files are committed, so the app needs no trimesh at run time;
run this again after changing the shipped device description. Sizes come from
`app.devices.parts.DeviceParts` (the description, plus drawing constants for what
it does not give); each part's frame is documented there. Plain GLB (no Draco or
meshopt compression: those need decoders from the network, or never render).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))   # run from a checkout

from app.devices.description import DeviceDescription  # noqa: E402
from app.devices.parts import (  # noqa: E402
    BASE_THICKNESS_M,
    HOUSING_DEPTH_M,
    HOUSING_WIDTH_M,
    LASER_HEIGHT_M,
    PLATFORM_THICKNESS_M,
    ROBOT_HEIGHT_M,
    ROBOT_RADIUS_M,
    ROD_RADIUS_M,
    WHEEL_RADIUS_M,
    WHEEL_TRACK_M,
    DeviceParts,
)

OUT = Path(__file__).resolve().parent / "meshes"
SECTIONS = 48


def coloured(mesh: trimesh.Trimesh, rgb) -> trimesh.Trimesh:
    mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=np.tile([*rgb, 255],
                                                                          (len(mesh.vertices), 1)))
    return mesh


def z_cylinder(radius: float, z0: float, z1: float, rgb) -> trimesh.Trimesh:
    m = trimesh.creation.cylinder(radius=radius, height=z1 - z0, sections=SECTIONS)
    m.apply_translation((0.0, 0.0, (z0 + z1) / 2))
    return coloured(m, rgb)


def box(extents, centre, rgb) -> trimesh.Trimesh:
    m = trimesh.creation.box(extents=extents)
    m.apply_translation(centre)
    return coloured(m, rgb)


def plate(outline: np.ndarray, z0: float, z1: float, rgb) -> trimesh.Trimesh:
    """A prism over a convex outline (counter-clockwise), from z0 to z1 [m]."""
    n = len(outline)
    v = np.vstack([np.column_stack([outline, np.full(n, z0)]),
                   np.column_stack([outline, np.full(n, z1)])])
    faces = [(0, j + 1, j) for j in range(1, n - 1)]                  # bottom (fan)
    faces += [(n, n + j, n + j + 1) for j in range(1, n - 1)]         # top
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, j, n + j), (i, n + j, n + i)]                   # sides
    m = trimesh.Trimesh(v, np.array(faces), process=True)
    m.fix_normals()
    return coloured(m, rgb)


def join(*parts: trimesh.Trimesh) -> trimesh.Trimesh:
    return trimesh.util.concatenate(parts)


def device_meshes(p: DeviceParts) -> dict[str, trimesh.Trimesh]:
    L, w, d = p.housing_length, HOUSING_WIDTH_M, HOUSING_DEPTH_M
    housing = join(
        box((w, d, 0.72 * L), (0.0, 0.0, 0.36 * L), (40, 40, 45)),            # motor + gears
        box((0.8 * w, 0.8 * d, 0.28 * L), (0.0, 0.0, 0.86 * L), (215, 215, 220)),  # guide
        z_cylinder(0.35 * d, 0.0, 0.012, (120, 120, 130)))                      # clevis
    rod = join(z_cylinder(ROD_RADIUS_M, -p.rod_length, -0.006, (200, 200, 205)),
               z_cylinder(1.6 * ROD_RADIUS_M, -0.006, 0.0, (120, 120, 130)))    # rod end
    r_handle = p.handle_radius
    knob = trimesh.creation.icosphere(subdivisions=3, radius=1.5 * r_handle)
    knob.apply_translation((0.0, 0.0, p.handle_length - 1.5 * r_handle))
    return {
        "base_plate": plate(p.base_outline, -BASE_THICKNESS_M, 0.0, (95, 95, 105)),
        "housing": housing,
        "rod": rod,
        "platform": plate(p.platform_outline, 0.0, PLATFORM_THICKNESS_M, (160, 160, 170)),
        "sensor": join(z_cylinder(p.sensor_diameter / 2, 0.0, 0.75 * p.sensor_height,
                                  (60, 60, 65)),
                       z_cylinder(0.4 * p.sensor_diameter, 0.75 * p.sensor_height,
                                  p.sensor_height, (185, 185, 190))),
        "handle": join(z_cylinder(r_handle, 0.0, p.handle_length - 1.5 * r_handle,
                                  (25, 25, 25)), coloured(knob, (200, 40, 40))),
    }


def robot_mesh() -> trimesh.Trimesh:
    """A TurtleBot3-Burger-like robot at real size: three plates, wheels, LDS on top.
    Origin between the wheels on the floor, x forward."""
    r, h = ROBOT_RADIUS_M, ROBOT_HEIGHT_M
    plates = [z_cylinder(0.66 * r, z, z + 0.004, (35, 35, 40)) for z in (0.035, 0.075, 0.115)]
    posts = [z_cylinder(0.004, 0.035, 0.15, (190, 190, 190)).apply_translation(
        (0.5 * r * np.cos(a), 0.5 * r * np.sin(a), 0.0)) for a in np.arange(4) * np.pi / 2
        + np.pi / 4]
    wheels = []
    for side in (1.0, -1.0):
        wheel = trimesh.creation.cylinder(radius=WHEEL_RADIUS_M, height=0.018, sections=SECTIONS)
        wheel.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0)))
        wheel.apply_translation((0.0, side * WHEEL_TRACK_M / 2, WHEEL_RADIUS_M))
        wheels.append(coloured(wheel, (20, 20, 20)))
    caster = coloured(trimesh.creation.icosphere(subdivisions=2, radius=0.01), (150, 150, 150))
    caster.apply_translation((-0.07, 0.0, 0.01))
    lds = join(z_cylinder(0.035, 0.15, LASER_HEIGHT_M - 0.006, (30, 30, 30)),
               z_cylinder(0.03, LASER_HEIGHT_M - 0.006, h, (220, 120, 30)))
    nose = box((0.02, 0.02, 0.01), (0.66 * r - 0.01, 0.0, 0.124), (240, 240, 240))
    return join(*plates, *posts, *wheels, caster, lds, nose)


def build(desc: DeviceDescription, out: Path) -> dict[str, Path]:
    out.mkdir(parents=True, exist_ok=True)
    meshes = {**device_meshes(DeviceParts.of(desc)), "robot": robot_mesh()}
    paths = {}
    for name, mesh in meshes.items():
        paths[name] = out / f"{name}.glb"
        paths[name].write_bytes(trimesh.exchange.gltf.export_glb(trimesh.Scene(mesh)))
    (out / "meshes.json").write_text(json.dumps(
        {"device": desc.name, "parts": sorted(meshes)}, indent=1) + "\n")
    return paths


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device-file", help="device description (default: the thesis device)")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    desc = (DeviceDescription.from_file(args.device_file) if args.device_file
            else DeviceDescription.default())
    for name, path in build(desc, args.out).items():
        print(f"{name:10s} {path} ({path.stat().st_size} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
