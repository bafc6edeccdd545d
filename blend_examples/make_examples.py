"""Writes the example .blend files of the project's own procedural meshes, each one mesh object with a
Basis and pose shape keys (plus a camera and a light, so that frames render as they are):

    blender -b --factory-startup --python blend_examples/make_examples.py -- [output folder]

column.blend        a capped 12-sided column (n-gon caps, quad sides) with five poses: Basis (straight),
                    Bend Left, Bend Right, Bend Forward, S Curve
twisted_bar.blend   a square bar (quads) that twists by 270 degrees and bends by 90: Basis, Twist 270,
                    Bend 90, Twist Bend
cloth.blend         an open 16 x 16 quad cloth fixed along one edge, waving: Basis (flat), Wave 0,
                    Wave 90, Wave 180, Wave 270 (a travelling wave; a closed path through them loops)

The geometry functions need only numpy and are imported by the add-on's tests and the main job.
"""

import math
import pathlib
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent


# -- geometry (numpy only) ---------------------------------------------------------------------------

def bend(positions, total_angle, axis="x", height=None):
    """Bends positions standing along z by `total_angle` radians over `height`, towards +axis."""
    positions = np.array(positions, dtype=np.float64)
    if total_angle == 0.0:
        return positions
    height = height or positions[:, 2].max()
    k = 0 if axis == "x" else 1
    radius = height / total_angle
    across, z = positions[:, k], positions[:, 2]
    angle = z / radius
    out = positions.copy()
    out[:, k] = radius - (radius - across) * np.cos(angle)
    out[:, 2] = (radius - across) * np.sin(angle)
    return out


def bend_profile(positions, curvature, samples=2001):
    """Bends positions standing along z with curvature(z) (radians per unit length, towards +x) along the
    way: each slice keeps its shape and turns with the centre line."""
    positions = np.array(positions, dtype=np.float64)
    z = np.linspace(0.0, positions[:, 2].max(), samples)
    kappa = curvature(z)
    step = np.diff(z)
    theta = np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * step)])
    cx = np.concatenate([[0.0], np.cumsum(0.5 * (np.sin(theta[1:]) + np.sin(theta[:-1])) * step)])
    cz = np.concatenate([[0.0], np.cumsum(0.5 * (np.cos(theta[1:]) + np.cos(theta[:-1])) * step)])
    t = np.interp(positions[:, 2], z, theta)
    out = positions.copy()
    out[:, 0] = np.interp(positions[:, 2], z, cx) + positions[:, 0] * np.cos(t)
    out[:, 2] = np.interp(positions[:, 2], z, cz) - positions[:, 0] * np.sin(t)
    return out


def twist(positions, total_angle, height=None):
    """Turns each horizontal slice about z by total_angle * z / height."""
    positions = np.array(positions, dtype=np.float64)
    height = height or positions[:, 2].max()
    angle = total_angle * positions[:, 2] / height
    c, s = np.cos(angle), np.sin(angle)
    out = positions.copy()
    out[:, 0] = c * positions[:, 0] - s * positions[:, 1]
    out[:, 1] = s * positions[:, 0] + c * positions[:, 1]
    return out


def column(sides=12, rings=24, radius=0.3, height=3.0):
    """(positions, polygons, poses): a capped column along z, n-gon caps and quad sides."""
    angles = 2.0 * np.pi * np.arange(sides) / sides
    positions = np.array([[radius * math.cos(a), radius * math.sin(a), height * r / rings]
                          for r in range(rings + 1) for a in angles])
    polygons = [[r * sides + j, r * sides + (j + 1) % sides, (r + 1) * sides + (j + 1) % sides, (r + 1) * sides + j]
                for r in range(rings) for j in range(sides)]
    polygons.append(list(reversed(range(sides))))
    polygons.append([rings * sides + j for j in range(sides)])
    s_curve = bend_profile(positions, lambda z: np.where(z < 0.5 * height, 1.0, -1.0) * math.radians(120.0) / height)
    poses = {
        "Bend Left": bend(positions, math.radians(100.0), "x"),
        "Bend Right": bend(positions, math.radians(-100.0), "x"),
        "Bend Forward": bend(positions, math.radians(100.0), "y"),
        "S Curve": s_curve,
    }
    return positions, polygons, poses


def twisted_bar(segments=40, width=0.3, height=4.0):
    """(positions, polygons, poses): a capped square bar along z that twists by 270 degrees and bends."""
    corners = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]) * width
    positions = np.array([[x, y, height * k / segments] for k in range(segments + 1) for x, y in corners])
    polygons = [[4 * k + i, 4 * k + (i + 1) % 4, 4 * (k + 1) + (i + 1) % 4, 4 * (k + 1) + i]
                for k in range(segments) for i in range(4)]
    polygons.append([3, 2, 1, 0])
    polygons.append([4 * segments + i for i in range(4)])
    twisted = twist(positions, math.radians(270.0))
    poses = {
        "Twist 270": twisted,
        "Bend 90": bend(positions, math.radians(90.0), "x"),
        "Twist Bend": bend(twisted, math.radians(90.0), "x"),
    }
    return positions, polygons, poses


def cloth(rows=16, columns=16, size=2.0, amplitude=0.35):
    """(positions, polygons, poses): an open quad grid in the xz plane hanging from its edge x = 0,
    with a wave travelling along x at four phases."""
    u, v = np.meshgrid(np.linspace(0.0, size, columns + 1), np.linspace(0.0, size, rows + 1))
    positions = np.column_stack([u.ravel(), np.zeros(u.size), v.ravel()])

    def index(r, c):
        return r * (columns + 1) + c
    polygons = [[index(r, c), index(r, c + 1), index(r + 1, c + 1), index(r + 1, c)]
                for r in range(rows) for c in range(columns)]
    poses = {}
    x = positions[:, 0]
    for degrees in (0, 90, 180, 270):
        phase = math.radians(degrees)
        pose = positions.copy()
        pose[:, 1] = amplitude * (x / size) * np.sin(2.0 * np.pi * x / size - phase) \
            * (1.0 + 0.15 * np.cos(np.pi * positions[:, 2] / size))
        # Keep each strip's length roughly: pull x in where the cloth bends out of its plane.
        pose[:, 0] = x - 0.25 * amplitude * (x / size) * np.abs(np.sin(2.0 * np.pi * x / size - phase)) * (x / size)
        poses[f"Wave {degrees}"] = pose
    return positions, polygons, poses


EXAMPLES = {
    "column": (column, "Column"),
    "twisted_bar": (twisted_bar, "Twisted Bar"),
    "cloth": (cloth, "Cloth"),
}


# -- Blender -------------------------------------------------------------------------------------------

def make_object(name, positions, polygons, poses, collection=None):
    """A mesh object with a Basis at `positions` and one shape key per pose (all values 0)."""
    import bpy
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(p) for p in positions], [], [list(p) for p in polygons])
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    (collection or bpy.context.scene.collection).objects.link(obj)
    obj.shape_key_add(name="Basis", from_mix=False)
    for pose_name, pose in poses.items():
        block = obj.shape_key_add(name=pose_name, from_mix=False)
        block.data.foreach_set("co", np.asarray(pose, dtype=np.float32).ravel())
        block.value = 0.0
    mesh.update()
    return obj


def add_camera_and_light(scene, obj, poses):
    """A camera framing the object in every pose, and a sun."""
    import bpy
    from mathutils import Vector
    points = np.vstack([np.asarray([v.co[:] for v in obj.data.vertices])] + [np.asarray(p) for p in poses.values()])
    lower, upper = points.min(axis=0), points.max(axis=0)
    centre = Vector(((lower + upper) / 2).tolist())
    radius = float(np.linalg.norm(upper - lower)) / 2
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    direction = Vector((1.0, -1.6, 0.7)).normalized()
    camera.location = centre + direction * radius * 3.9
    camera.rotation_euler = (-direction).to_track_quat('-Z', 'Y').to_euler()
    camera.data.lens = 50
    scene.camera = camera
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    sun.rotation_euler = (math.radians(40), math.radians(10), math.radians(30))
    scene.collection.objects.link(sun)
    world = bpy.data.worlds.new("World")
    world.color = (0.22, 0.22, 0.24)
    scene.world = world
    scene.render.engine = 'BLENDER_WORKBENCH'
    scene.render.resolution_x, scene.render.resolution_y = 480, 360
    scene.frame_start, scene.frame_end = 1, 48


def build_example(key):
    """Builds example `key` into the current (empty) file; returns the object."""
    import bpy
    function, name = EXAMPLES[key]
    positions, polygons, poses = function()
    scene = bpy.context.scene
    obj = make_object(name, positions, polygons, poses)
    add_camera_and_light(scene, obj, poses)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    return obj


def main(out):
    import bpy
    out.mkdir(parents=True, exist_ok=True)
    for key in EXAMPLES:
        bpy.ops.wm.read_factory_settings(use_empty=True)
        bpy.context.preferences.filepaths.save_version = 0     # no .blend1 backups next to the examples
        obj = build_example(key)
        path = out / f"{key}.blend"
        bpy.ops.wm.save_as_mainfile(filepath=str(path), compress=True)
        print(f"wrote {path}: '{obj.name}', {len(obj.data.vertices)} vertices, "
              f"{len(obj.data.shape_keys.key_blocks)} shape keys, {path.stat().st_size / 1024:.0f} KiB")


if __name__ == "__main__":
    arguments = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    main(pathlib.Path(arguments[0]) if arguments else HERE)
