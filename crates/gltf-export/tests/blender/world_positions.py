"""Blender as an independent reader of choreo's files: imports a .glb/.gltf
(bpy.ops.import_scene.gltf) or a .bvh (bpy.ops.import_anim.bvh) into an empty scene and
prints the world position of every bone's head at the requested frames, as JSON:

    python world_positions.py FILE FPS FRAME [FRAME ...]          (bpy, the Blender module)
    blender -b --python world_positions.py -- FILE FPS FRAME ...   (Blender itself)

{"bones": ["Hips", ...], "fps": f, "frames": [{"frame": 0, "positions": {"Hips": [x, y, z]}}]}

Positions are turned back from Blender's Z-up world into the files' Y-up one (both importers
turn Y up into Z up: Blender (x, y, z) is the file's (x, -z, y)). Frame k of the motion is
Blender frame ``first + k`` of the imported action, where ``first`` is where the importer put
the first key; the scene's frame rate is set to FPS, the motion's, before importing, so
that one frame of the file is one frame of the scene (glTF keys are seconds, which the
importer turns into frames at the scene's rate).
"""

import json
import sys

import bpy


def arguments():
    argv = sys.argv
    if "--" in argv:
        argv = argv[argv.index("--") + 1 :]
    else:
        argv = argv[1:]
    if len(argv) < 3:
        sys.exit("usage: world_positions.py FILE FPS FRAME [FRAME ...]")
    return argv[0], float(argv[1]), [int(frame) for frame in argv[2:]]


def set_fps(scene, fps):
    # Blender keeps the rate as an integer over a float base.
    scene.render.fps = max(1, round(fps))
    scene.render.fps_base = scene.render.fps / fps


def main():
    path, fps, frames = arguments()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    set_fps(scene, fps)
    if path.lower().endswith(".bvh"):
        bpy.ops.import_anim.bvh(
            filepath=path,
            global_scale=1.0,
            frame_start=1,
            use_fps_scale=False,
            update_scene_fps=False,
            update_scene_duration=True,
            rotate_mode="NATIVE",
            axis_forward="-Z",
            axis_up="Y",
        )
    else:
        # glTF keys are in seconds; the importer turns them into frames at the scene's rate.
        bpy.ops.import_scene.gltf(filepath=path)
    armatures = [o for o in scene.objects if o.type == "ARMATURE"]
    if len(armatures) != 1:
        sys.exit(f"{path}: expected one armature, found {len(armatures)}")
    armature = armatures[0]
    action = armature.animation_data.action if armature.animation_data else None
    if action is None:
        sys.exit(f"{path}: the armature has no action")
    first = action.frame_range[0]
    out = []
    for frame in frames:
        whole = int(first + frame)
        scene.frame_set(whole, subframe=first + frame - whole)
        bpy.context.view_layer.update()
        positions = {}
        for bone in armature.pose.bones:
            x, y, z = armature.matrix_world @ bone.head
            positions[bone.name] = [x, z, -y]
        out.append({"frame": frame, "positions": positions})
    json.dump(
        {
            "bones": [bone.name for bone in armature.pose.bones],
            "fps": scene.render.fps / scene.render.fps_base,
            "first": first,
            "last": action.frame_range[1],
            "frames": out,
        },
        sys.stdout,
    )


main()
