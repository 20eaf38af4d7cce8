# Imports MOJO exports into Blender (a real client) and measures what Blender shows against
# truth computed by the engine: skinned vertices of glTF bodies (world space, every vertex) and
# BVH joint positions. Run: blender -b --factory-startup -noaudio --python check_import.py -- MANIFEST.json
# The manifest lists checks:
#   {"kind": "gltf", "file": F.glb, "fps": 15, "action": "sample_1_body" or "", "frame": 3,
#    "objects": ["body_mesh"], "truth": T.f32 ([V, 3] float32, glTF frame: metres, Y up)}
#   {"kind": "bvh", "file": F.bvh, "frame": 3, "joints": ["pelvis", ...],
#    "truth": T.f32 ([J, 3] float32, metres, Y up)}
# and prints one line "MOJO_CHECK {json}" with the names Blender gave and the worst errors (m):
# the symmetric nearest-vertex (Hausdorff) distance between Blender's mesh and the truth for glTF,
# the largest joint distance for BVH.
#
# Debian 12's Blender 3.4 runs on Python 3.11 and numpy 1.24, which need two work-arounds
# (docs/studio.md): numpy.bool (removed in numpy 1.24, used by the glTF importer) and the 'rU'
# open mode (removed in Python 3.11, used by the BVH importer).
import builtins
import json
import sys

import bpy
import numpy
from mathutils import Vector
from mathutils.kdtree import KDTree

if not hasattr(numpy, "bool"):
    numpy.bool = numpy.bool_
_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", "") if isinstance(mode, str) else mode, *args, **kwargs)


builtins.open = _open_without_u


def to_y_up(v):  # Blender (Z up, -Y forward) -> glTF/BVH (Y up, +Z forward)
    return Vector((v.x, v.z, -v.y))


def kdtree(points):
    t = KDTree(len(points))
    for i, p in enumerate(points):
        t.insert(p, i)
    t.balance()
    return t


def hausdorff(a, b):
    ta, tb = kdtree(a), kdtree(b)
    worst_ab = max(tb.find(p)[2] for p in a)
    worst_ba = max(ta.find(p)[2] for p in b)
    return max(worst_ab, worst_ba)


def load(check):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    if check["kind"] == "gltf":
        scene.render.fps = int(round(check["fps"]))  # glTF times are seconds
        scene.render.fps_base = scene.render.fps / check["fps"]
        bpy.ops.import_scene.gltf(filepath=check["file"])
    else:
        bpy.ops.import_anim.bvh(filepath=check["file"], update_scene_fps=True,
                                update_scene_duration=True)


def run(check):
    load(check)
    scene = bpy.context.scene
    report = {"kind": check["kind"], "file": check["file"], "frame": check["frame"],
              "objects": sorted(o.name for o in bpy.data.objects),
              "actions": sorted(a.name for a in bpy.data.actions),
              "fps": scene.render.fps / scene.render.fps_base}
    truth = numpy.fromfile(check["truth"], dtype=numpy.float32).reshape(-1, 3)
    if check["kind"] == "gltf":
        if check.get("action"):
            for o in bpy.data.objects:
                if o.type == "ARMATURE" and o.animation_data:
                    for t in o.animation_data.nla_tracks:
                        t.mute = True
                    o.animation_data.action = bpy.data.actions[check["action"]]
        scene.frame_set(check["frame"])
        depsgraph = bpy.context.evaluated_depsgraph_get()
        points = []
        for name in check["objects"]:
            ob = bpy.data.objects[name].evaluated_get(depsgraph)
            mw = ob.matrix_world
            points += [to_y_up(mw @ v.co) for v in ob.to_mesh().vertices]
            ob.to_mesh_clear()
        report["vertices"] = len(points)
        report["worst_m"] = hausdorff(points, [Vector(p) for p in truth])
    else:
        arm = next(o for o in bpy.data.objects if o.type == "ARMATURE")
        scene.frame_set(scene.frame_start + check["frame"])
        worst = 0.0
        for name, p in zip(check["joints"], truth):
            head = to_y_up(arm.matrix_world @ arm.pose.bones[name].head)
            worst = max(worst, (head - Vector(p)).length)
        report["bones"] = sorted(b.name for b in arm.pose.bones)
        report["frame_start"] = scene.frame_start
        report["worst_m"] = worst
    return report


manifest = json.load(open(sys.argv[sys.argv.index("--") + 1]))
for check in manifest["checks"]:
    print("MOJO_CHECK " + json.dumps(run(check)), flush=True)
