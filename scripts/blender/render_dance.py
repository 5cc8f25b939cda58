"""Render a BVH dance in Blender: armature, a simple body, the song, a camera, a video.

Run with Blender's own Python (Blender 3.4 or later):

    blender -b --python scripts/blender/render_dance.py -- IN.bvh OUT.mp4 [--audio SONG]
        [--audio-offset SECONDS] [--size 640x480] [--frames N] [--engine WORKBENCH|EEVEE|CYCLES]
        [--info INFO.json]

OUT ending in .mp4 writes an H.264 video (with the song as AAC when --audio is given); any other
OUT is an image path pattern such as /tmp/frame_####.png, rendering one PNG per frame.
--frames N renders only the first N frames. --info writes what Blender made of the file
(bones, frames, fps) as JSON, which crates/render/tests/blender.rs checks.

The body is made of bone-shaped meshes (an octahedron along each bone, like Blender's own bone
display), parented to the bones, so it renders with any engine; no outside assets are used.
"""

import argparse
import builtins
import json
import math
import sys

import bpy
import mathutils


def arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="render_dance.py", description=__doc__.split("\n")[0])
    parser.add_argument("bvh", help="the BVH file")
    parser.add_argument("output", help="OUT.mp4, or an image pattern like frame_####.png")
    parser.add_argument("--audio", help="a song to add as a sound strip")
    parser.add_argument("--audio-offset", type=float, default=0.0,
                        help="seconds into the song that play with the first frame")
    parser.add_argument("--size", default="640x480", help="WIDTHxHEIGHT in pixels")
    parser.add_argument("--frames", type=int, help="render only the first N frames")
    parser.add_argument("--engine", default="WORKBENCH", choices=["WORKBENCH", "EEVEE", "CYCLES"])
    parser.add_argument("--info", help="write bones, frames and fps as JSON here")
    return parser.parse_args(argv)


def import_bvh(path):
    """Imports the BVH file as an armature with its action; returns the armature object."""
    import io_anim_bvh.import_bvh as importer

    # Blender 3.4's importer opens the file with mode 'rU', which Python 3.11 removed
    # ("ValueError: invalid mode: 'rU'"). Give the importer module its own `open` that drops
    # the 'U' (universal newlines are the default in Python 3 anyway).
    def open_without_u(file, mode="r", *args, **kwargs):
        return builtins.open(file, mode.replace("U", ""), *args, **kwargs)

    importer.open = open_without_u
    before = set(bpy.data.objects)
    bpy.ops.import_anim.bvh(
        filepath=path,
        rotate_mode="NATIVE",
        axis_forward="-Z",
        axis_up="Y",
        update_scene_fps=True,
        update_scene_duration=True,
        use_fps_scale=False,
        frame_start=1,
    )
    armatures = [o for o in bpy.data.objects if o not in before and o.type == "ARMATURE"]
    if not armatures:
        raise SystemExit(f"{path}: the BVH importer made no armature")
    return armatures[0]


def frame_range(armature):
    """First and last frame of the armature's action, and the number of keyed frames."""
    action = armature.animation_data.action
    first, last = (int(round(f)) for f in action.frame_range)
    keyed = max(len(curve.keyframe_points) for curve in action.fcurves)
    return first, last, keyed


def material(name, rgba):
    mat = bpy.data.materials.new(name)
    mat.diffuse_color = rgba  # Workbench's colour
    mat.use_nodes = True
    principled = mat.node_tree.nodes.get("Principled BSDF")
    if principled is not None:  # Eevee's and Cycles' colour
        principled.inputs["Base Color"].default_value = rgba
        principled.inputs["Roughness"].default_value = 0.6
    return mat


def add_body(armature, colour):
    """An octahedron along each bone, parented to it: a bone-shaped body that any engine renders."""
    body_material = material("choreo body", colour)
    for bone in armature.data.bones:
        length = bone.length
        if length < 1e-6:
            continue
        width = 0.09 * length
        # Bone parenting puts the child's origin at the bone's tail, Y along the bone, so the
        # bone runs from y = -length (head) to y = 0 (tail).
        waist = -0.8 * length
        vertices = [(0, -length, 0), (width, waist, 0), (0, waist, width), (-width, waist, 0),
                    (0, waist, -width), (0, 0, 0)]
        faces = [(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 1),
                 (5, 2, 1), (5, 3, 2), (5, 4, 3), (5, 1, 4)]
        mesh = bpy.data.meshes.new(f"body {bone.name}")
        mesh.from_pydata(vertices, [], faces)
        mesh.materials.append(body_material)
        part = bpy.data.objects.new(f"body {bone.name}", mesh)
        bpy.context.scene.collection.objects.link(part)
        part.parent = armature
        part.parent_type = "BONE"
        part.parent_bone = bone.name
        part.matrix_parent_inverse = mathutils.Matrix.Identity(4)


def dance_bounds(armature, first, last):
    """World-space box around every bone's head and tail, sampled over the frames."""
    scene = bpy.context.scene
    low = mathutils.Vector((math.inf,) * 3)
    high = mathutils.Vector((-math.inf,) * 3)
    step = max(1, (last - first) // 60)
    for frame in list(range(first, last + 1, step)) + [last]:
        scene.frame_set(frame)
        for pose_bone in armature.pose.bones:
            for point in (pose_bone.head, pose_bone.tail):
                world = armature.matrix_world @ point
                low = mathutils.Vector(map(min, low, world))
                high = mathutils.Vector(map(max, high, world))
    scene.frame_set(first)
    return low, high


def add_stage(low, high, width, height):
    """Floor, sun and a camera in front (-Y: the BVH figure faces +Z, imported as -Y) that keeps
    the whole box in view."""
    scene = bpy.context.scene
    scene.world = bpy.data.worlds.new("choreo world")
    scene.world.color = (0.85, 0.85, 0.83)
    centre = (low + high) / 2
    size = high - low
    floor_size = 3 * max(size.x, size.y, size.z)
    bpy.ops.mesh.primitive_plane_add(size=floor_size, location=(centre.x, centre.y, low.z))
    bpy.context.object.data.materials.append(material("choreo floor", (0.8, 0.8, 0.78, 1)))

    bpy.ops.object.light_add(type="SUN", location=(centre.x, centre.y - size.y, high.z + size.z))
    bpy.context.object.rotation_euler = (math.radians(50), 0, math.radians(-30))

    camera_data = bpy.data.cameras.new("choreo camera")
    camera = bpy.data.objects.new("choreo camera", camera_data)
    scene.collection.objects.link(camera)
    scene.camera = camera
    # With the default sensor fit, the sensor width spans the picture's longer side.
    aspect = width / height
    half_long = camera_data.angle_x / 2
    if aspect >= 1:
        half_horizontal, half_vertical = half_long, math.atan(math.tan(half_long) / aspect)
    else:
        half_vertical, half_horizontal = half_long, math.atan(math.tan(half_long) * aspect)
    distance = 1.15 * max(size.z / 2 / math.tan(half_vertical),
                          size.x / 2 / math.tan(half_horizontal)) + size.y / 2
    pitch = math.radians(8)
    camera.location = (centre.x, centre.y - distance * math.cos(pitch),
                       centre.z + distance * math.sin(pitch))
    direction = mathutils.Vector(centre) - camera.location
    camera.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
    camera_data.clip_end = 10 * distance + floor_size


def add_song(path, offset_seconds):
    scene = bpy.context.scene
    fps = scene.render.fps / scene.render.fps_base
    editor = scene.sequence_editor_create()
    # Start the strip early by the offset, so that the song's time `offset` plays at frame 1.
    strip = editor.sequences.new_sound("song", path, channel=1,
                                       frame_start=scene.frame_start - round(offset_seconds * fps))
    return strip


def set_output(output, engine, width, height, with_audio):
    scene = bpy.context.scene
    scene.render.engine = {"WORKBENCH": "BLENDER_WORKBENCH", "EEVEE": "BLENDER_EEVEE",
                           "CYCLES": "CYCLES"}[engine]
    if engine == "WORKBENCH":
        scene.display.shading.light = "STUDIO"
        scene.display.shading.color_type = "MATERIAL"
    if engine == "CYCLES":
        scene.cycles.samples = 16
    scene.render.resolution_x = width
    scene.render.resolution_y = height
    scene.render.resolution_percentage = 100
    scene.render.filepath = output
    if output.lower().endswith(".mp4"):
        scene.render.image_settings.file_format = "FFMPEG"
        scene.render.ffmpeg.format = "MPEG4"
        scene.render.ffmpeg.codec = "H264"
        scene.render.ffmpeg.constant_rate_factor = "MEDIUM"
        scene.render.ffmpeg.audio_codec = "AAC" if with_audio else "NONE"
    else:
        scene.render.image_settings.file_format = "PNG"


def main():
    args = arguments()
    width, height = (int(v) for v in args.size.lower().split("x"))
    bpy.ops.wm.read_factory_settings(use_empty=True)
    armature = import_bvh(args.bvh)
    first, last, keyed = frame_range(armature)
    scene = bpy.context.scene
    scene.frame_start = first
    scene.frame_end = last if args.frames is None else min(last, first + args.frames - 1)
    info = {
        "bones": len(armature.data.bones),
        "frames": last - first + 1,
        "keyed_frames": keyed,
        "fps": scene.render.fps / scene.render.fps_base,
    }
    print("choreo: imported", json.dumps(info))
    if args.info:
        with open(args.info, "w") as file:
            json.dump(info, file)

    add_body(armature, (0.12, 0.3, 0.67, 1))
    low, high = dance_bounds(armature, first, last)
    add_stage(low, high, width, height)
    if args.audio:
        add_song(args.audio, args.audio_offset)
    set_output(args.output, args.engine, width, height, args.audio is not None)
    bpy.ops.render.render(animation=True)


main()
