#!/usr/bin/env python3
"""Writes the hand-made seed corpora under fuzz/corpus/ (run from anywhere).

Every seed is synthetic: hand-written BVH text, sine tones, dataset.toml texts, a thesis
model directory's config.toml, manifest.json and pointer texts, and small choreography
libraries (library.json, rotations.npy and root.npy, one after the other). Nothing
comes from the shared data (its licences forbid copying it into the repository);
scripts/fuzz.sh passes those folders to libFuzzer as extra read-only corpora at run time.

Needs Python 3 and, for the MP3/OGG/FLAC seeds, ffmpeg on PATH (skipped with a note if
absent). Re-running rewrites the seeds; the names are stable.
"""

import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import wave

ROOT = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(ROOT, "corpus")


def write(target, name, data):
    folder = os.path.join(CORPUS, target)
    os.makedirs(folder, exist_ok=True)
    if isinstance(data, str):
        data = data.encode("utf-8")
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data)


# ---------------------------------------------------------------------------------- BVH

def bvh_seeds():
    t = "bvh_parse_write"
    write(t, "minimal.bvh", """HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Head
\t{
\t\tOFFSET 0 10 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 5 0
\t\t}
\t}
}
MOTION
Frames: 2
Frame Time: .0333333
0 90 0 0 0 0 0 0 0
1 90 0 0 0 0 5.1072e-06 -45 0
""")
    # Mixamo names, CRLF, a byte order mark, tabs between OFFSET values, `Frames:\t`.
    text = ("\ufeffHIERARCHY\r\nROOT mixamorig:Hips\r\n{\r\n\tOFFSET\t0.0\t98.5\t-1.25\r\n"
            "\tCHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\r\n"
            "\tJOINT mixamorig:Spine\r\n\t{\r\n\t\tOFFSET\t0\t9.9\t0\r\n"
            "\t\tCHANNELS 3 Yrotation Xrotation Zrotation\r\n"
            "\t\tJOINT mixamorig:LeftUpLeg\r\n\t\t{\r\n\t\t\tOFFSET 8.9 -6.5 0.1\r\n"
            "\t\t\tCHANNELS 3 Yrotation Xrotation Zrotation\r\n"
            "\t\t\tEnd Site\r\n\t\t\t{\r\n\t\t\t\tOFFSET 0 -40 0\r\n\t\t\t}\r\n\t\t}\r\n\t}\r\n}\r\n"
            "MOTION\r\nFrames:\t3\r\nFrame Time:\t0.0333333\r\n")
    for i in range(3):
        text += "\t".join(f"{(i * 7 + j) * 0.37 - 3:.4f}" for j in range(12)) + "\r\n"
    write(t, "mixamo_crlf_bom.bvh", text)
    # 6 channels on every joint, ZXY, scientific notation, 30 fps.
    text = "HIERARCHY\nROOT joint_Root\n{\n\tOFFSET 0.000000 0.000000 0.000000\n"
    text += "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    text += "\tJOINT Hips\n\t{\n\t\tOFFSET 0.0 9.5e+01 -1.2e-02\n"
    text += "\t\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    text += "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 1.5E1 0\n\t\t}\n\t}\n}\n"
    text += "MOTION\nFrames: 2\nFrame Time: 0.033333\n"
    text += "1.0e+00 -2.5e-01 5.1072e-06 1e1 -1E-3 0 0 0 0 1.5e2 -1.5e2 3\n" * 2
    write(t, "sixchannels_scientific.bvh", text)
    # ZYX root, 120 fps, several roots, 0 frames.
    write(t, "two_roots_zero_frames.bvh", """HIERARCHY
ROOT A
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  End Site
  {
    OFFSET 0 1 0
  }
}
ROOT B
{
  OFFSET 1 0 0
  CHANNELS 3 Xrotation Yrotation Zrotation
}
MOTION
Frames: 0
Frame Time: .0083333
""")
    # Lowercase keywords, brace on the name line, CHANNELS 0, values not one frame per line.
    write(t, "lowercase_braces_on_line.bvh", """hierarchy
root Body {
offset 0 0 0
channels 3 xposition yposition zposition
joint Arm {
offset 1 2 3
channels 0
joint Hand {
offset 0 1 0
channels 1 zrotation
end site {
offset 0 0.5 0
}
}
}
}
motion
frames: 3
frame time: 0.1
1 2 3 4
5 6 7 8 9 10 11
12
""")
    # Names with spaces, odd numbers (+1, 1., -.5, long digits, big exponents).
    write(t, "odd_numbers.bvh", """HIERARCHY
ROOT Root Bone
{
\tOFFSET +1 1. -.5
\tCHANNELS 3 Xrotation Yrotation Zrotation
\tJOINT Left Arm
\t{
\t\tOFFSET 0.12345678901234567890 -1e-300 1e300
\t\tCHANNELS 3 Xrotation Zrotation Yrotation
\t}
}
MOTION
Frames: 2
Frame Time: 10
0.1234567890123456789 -0 +0 1e-320 -1.7976931348623157e308 1.7976931348623157e308
-.0 .5 5. 00012 -00.5e+0001 9007199254740993
""")
    # A chain 40 deep, each joint 3 channels, one frame.
    depth = 40
    lines = ["HIERARCHY"]
    for d in range(depth):
        pad = "\t" * d
        lines.append(f"{pad}{'ROOT' if d == 0 else 'JOINT'} j{d}")
        lines.append(pad + "{")
        lines.append(pad + "\tOFFSET 0 1 0")
        lines.append(pad + "\tCHANNELS 3 Zrotation Xrotation Yrotation")
    lines.append("\t" * depth + "End Site")
    lines.append("\t" * depth + "{")
    lines.append("\t" * depth + "\tOFFSET 0 1 0")
    lines.append("\t" * depth + "}")
    for d in reversed(range(depth)):
        lines.append("\t" * d + "}")
    lines += ["MOTION", "Frames: 1", "Frame Time: 0.0001"]
    lines.append(" ".join(str(i % 90) for i in range(3 * depth)))
    write(t, "deep_chain.bvh", "\n".join(lines) + "\n")
    # A wide skeleton: 30 children of the root, 4 frames.
    lines = ["HIERARCHY", "ROOT Hips", "{", "\tOFFSET 0 0 0",
             "\tCHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation"]
    for c in range(30):
        lines += [f"\tJOINT c{c}", "\t{", f"\t\tOFFSET {c} 0 {-c}",
                  "\t\tCHANNELS 3 Yrotation Zrotation Xrotation", "\t}"]
    lines += ["}", "MOTION", "Frames: 4", "Frame Time: 0.008333333333333333"]
    for f in range(4):
        lines.append(" ".join(f"{(f * 31 + v) % 360 - 180}.25" for v in range(6 + 90)))
    write(t, "wide.bvh", "\n".join(lines) + "\n")
    # Broken files: every error path is a seed too.
    write(t, "err_unclosed.bvh", "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 1 Xrotation\nMOTION\nFrames: 1\nFrame Time: 0.1\n0\n")
    write(t, "err_frame_count.bvh", "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 2 Xrotation Yrotation\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n1 2 3\n")
    write(t, "err_bad_channel.bvh", "HIERARCHY\nROOT Hips\n{\n\tCHANNELS 1 Xrot\n}\n")
    write(t, "err_frame_time.bvh", "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n}\nMOTION\nFrames: 1\nFrame Time: 0\n")
    write(t, "err_duplicate.bvh", "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n\tJOINT Hips\n\t{\n\t\tOFFSET 0 0 0\n\t\tCHANNELS 0\n\t}\n}\nMOTION\nFrames: 0\nFrame Time: 1\n")
    write(t, "err_nan.bvh", "HIERARCHY\nROOT Hips\n{\n\tOFFSET nan inf 0\n\tCHANNELS 1 Zrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.5\ninf\n")
    write(t, "err_huge_frames.bvh", "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 1 Zrotation\n}\nMOTION\nFrames: 99999999999999999999\nFrame Time: 0.5\n1\n")
    write(t, "err_empty.bvh", "   \n\t\n")


# -------------------------------------------------------------------------------- audio

def tone(n, rate, freq=440.0, amp=0.5):
    return [amp * math.sin(2 * math.pi * freq * i / rate) for i in range(n)]


def pcm_wav(path, rate, channels, width, seconds):
    n = int(rate * seconds)
    samples = tone(n, rate)
    with wave.open(path, "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(width)
        w.setframerate(rate)
        frames = bytearray()
        for s in samples:
            for c in range(channels):
                v = s if c == 0 else -s
                if width == 1:
                    frames += struct.pack("<B", int(128 + v * 127))
                elif width == 2:
                    frames += struct.pack("<h", int(v * 32767))
                elif width == 3:
                    frames += struct.pack("<i", int(v * 8388607))[:3]
                else:
                    frames += struct.pack("<i", int(v * 2147483647))
        w.writeframes(bytes(frames))


def float_wav(rate, channels, seconds):
    n = int(rate * seconds)
    data = b"".join(struct.pack("<" + "f" * channels, *([s] * channels)) for s in tone(n, rate))
    fmt = struct.pack("<HHIIHH", 3, channels, rate, rate * 4 * channels, 4 * channels, 32)
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt
    body += b"data" + struct.pack("<I", len(data)) + data
    return b"RIFF" + struct.pack("<I", len(body)) + body


def audio_seeds():
    t = "audio_decode_features"
    with tempfile.TemporaryDirectory() as tmp:
        for name, rate, channels, width, seconds in [
            ("pcm16_mono_8k.wav", 8000, 1, 2, 0.06),
            ("pcm16_stereo_44k.wav", 44100, 2, 2, 0.02),
            ("pcm8_mono_16k.wav", 16000, 1, 1, 0.05),
            ("pcm24_stereo_22k.wav", 22050, 2, 3, 0.02),
            ("pcm32_mono_4k.wav", 4000, 1, 4, 0.1),
        ]:
            path = os.path.join(tmp, name)
            pcm_wav(path, rate, channels, width, seconds)
            with open(path, "rb") as f:
                write(t, name, f.read())
        write(t, "float32_mono_16k.wav", float_wav(16000, 1, 0.05))
        write(t, "float32_stereo_48k.wav", float_wav(48000, 2, 0.01))
        # A header that declares more data than the file holds.
        write(t, "truncated.wav", float_wav(16000, 1, 0.05)[:300])
        if shutil.which("ffmpeg") is None:
            print("ffmpeg not found: no MP3/OGG/FLAC seeds", file=sys.stderr)
            return
        for name, args in [
            ("mono_16k.mp3", ["-ar", "16000", "-ac", "1", "-c:a", "libmp3lame", "-b:a", "32k"]),
            ("stereo_44k.mp3", ["-ar", "44100", "-ac", "2", "-c:a", "libmp3lame", "-b:a", "64k",
                                "-id3v2_version", "3", "-metadata", "title=seed"]),
            ("mono_22k_vbr.mp3", ["-ar", "22050", "-ac", "1", "-c:a", "libmp3lame", "-q:a", "9"]),
            ("mono_16k.ogg", ["-ar", "16000", "-ac", "1", "-c:a", "libvorbis", "-q:a", "0"]),
            ("stereo_44k.ogg", ["-ar", "44100", "-ac", "2", "-c:a", "libvorbis", "-q:a", "-1"]),
            ("mono_8k.flac", ["-ar", "8000", "-ac", "1", "-c:a", "flac", "-sample_fmt", "s16"]),
            ("stereo_48k_24bit.flac", ["-ar", "48000", "-ac", "2", "-c:a", "flac",
                                       "-sample_fmt", "s32", "-bits_per_raw_sample", "24"]),
            ("surround_extensible.wav", ["-ar", "16000", "-ac", "6", "-c:a", "pcm_s24le"]),
        ]:
            path = os.path.join(tmp, name)
            seconds = "0.05" if name.endswith("flac") or name.endswith("wav") else "0.3"
            subprocess.run(
                ["ffmpeg", "-loglevel", "error", "-y", "-f", "lavfi", "-i",
                 f"sine=frequency=440:sample_rate=48000:duration={seconds}",
                 "-map_metadata", "-1", *args, path],
                check=True)
            with open(path, "rb") as f:
                write(t, name, f.read())
    write(t, "not_audio.txt", "this is not audio\n")
    write(t, "riff_header_only.wav", b"RIFF\x24\x00\x00\x00WAVE")


# ------------------------------------------------------------------------------ dataset

def dataset_seeds():
    t = "dataset_manifest"
    write(t, "doc_example.toml", """
[[pair]]
motion = "DANCE_C_2.bvh"
audio = "songs/DANCE_C_2.mp3"
audio_offset_s = 6.24
split = "val"
""")
    write(t, "three_splits.toml", """# A small data set.
[[pair]]
motion = "motion/a.bvh"
audio = "audio/a.wav"
audio_offset_s = 0.0
split = "train"

[[pair]]
motion = "motion/b.bvh"
audio = "/absolute/b.flac"
audio_offset_s = -1.5e-3
split = "test"

[[pair]]
motion = 'C:\\\\data\\\\c.bvh'
audio = '''c.ogg'''
audio_offset_s = 1e3
""")
    write(t, "defaults.toml", '[[pair]]\nmotion = "a.bvh"\naudio = "a.mp3"\n')
    write(t, "empty.toml", "")
    write(t, "inline_array.toml",
          'pair = [ { motion = "a.bvh", audio = "a.mp3", audio_offset_s = 2 },'
          ' { motion = "ünïcødé 舞.bvh", audio = "b\\u00e9.mp3", split = "train" } ]\n')
    write(t, "err_unknown_key.toml", '[[pair]]\nmotion = "a.bvh"\naudio = "a.mp3"\ntempo = 120\n')
    write(t, "err_nan_offset.toml", '[[pair]]\nmotion = "a.bvh"\naudio = "a.mp3"\naudio_offset_s = nan\n')
    write(t, "err_inf_offset.toml", '[[pair]]\nmotion = "a.bvh"\naudio = "a.mp3"\naudio_offset_s = -inf\n')
    write(t, "err_bad_split.toml", '[[pair]]\nmotion = "a.bvh"\naudio = "a.mp3"\nsplit = "holdout"\n')
    write(t, "err_syntax.toml", '[[pair]\nmotion = "a.bvh\n')
    write(t, "err_missing_audio.toml", '[[pair]]\nmotion = "a.bvh"\n')
    write(t, "other_tables.toml", '[meta]\nname = "x"\n[[pair]]\nmotion = "a"\naudio = "b"\n'
          'audio_offset_s = 0x10\n')
    write(t, "multiline_strings.toml",
          '[[pair]]\nmotion = """\nmulti\\\n  line.bvh"""\naudio = "tab\\there.mp3"\n'
          'audio_offset_s = +inf_not\n')


# ------------------------------------------------------------------------ model files

MANIFEST_FILES = ["config.toml", "normaliser.json", "skeleton.bvh", "progress.json",
                  "weights.bpk"]


def manifest(files, **fields):
    body = {"input_dim": 755, "joints": 17, "step": 1400}
    body.update(fields)
    body["files"] = {name: "0123456789abcdef" for name in files}
    import json
    return json.dumps(body, indent=2)


COMPLETE_CONFIG = """fps = 26.0

[model]
input_dim = 755
joints = 17
hidden = 300
lstm_layers = 3
dropout = 0.4

[training]
learning_rate = 0.006
adam_epsilon = 1e-7
epochs = 100
early_stopping_patience = 10
early_stopping_min_delta = 0.0
gradient_clip_norm = 1.0
checkpoint_every_steps = 200
seed = 42

[training.windows]
length = 256
stride = 128
batch_size = 16
"""


def model_file_seeds():
    t = "model_files"
    # config.toml: a model's complete file (the built-in model's keys) and --config files.
    write(t, "config_complete.toml", COMPLETE_CONFIG)
    write(t, "err_config_complete_nan.toml",
          COMPLETE_CONFIG.replace("early_stopping_min_delta = 0.0", "early_stopping_min_delta = nan")
          .replace("gradient_clip_norm = 1.0", "gradient_clip_norm = -inf"))
    write(t, "config_partial.toml", "[training]\nepochs = 7\n\n[training.windows]\nlength = 0\n")
    write(t, "config_dotted.toml", "model.hidden = 8\ntraining.windows.batch_size = 2\nfps = 30\n")
    write(t, "config_inline.toml", "training = { seed = 1, windows = { stride = 64 } }\n")
    write(t, "err_config_typo.toml", "fpz = 3\n[training]\nepochz = 1\n")
    write(t, "err_config_range.toml", "fps = 1e9\n[model]\ndropout = 1.5\n")
    write(t, "err_config_nan.toml", "[training]\nearly_stopping_min_delta = nan\nadam_epsilon = inf\n")
    write(t, "err_config_type.toml", "model = 3\n[training]\nepochs = \"many\"\nseed = -1\n")
    write(t, "err_config_syntax.toml", "[model\nhidden = \n")
    # manifest.json
    write(t, "manifest.json", manifest(MANIFEST_FILES + ["optimizer.bpk"]))
    write(t, "err_manifest_path.json", manifest(MANIFEST_FILES + ["../../../../dev/zero"]))
    write(t, "err_manifest_absolute.json", manifest(MANIFEST_FILES + ["/etc/passwd"]))
    write(t, "err_manifest_missing.json", manifest(MANIFEST_FILES[:-1]))
    write(t, "err_manifest_negative.json", manifest(MANIFEST_FILES, step=-1))
    write(t, "err_manifest_syntax.json", '{"input_dim": 755,\n "files": {"config.toml": }')
    # MODEL / CHECKPOINT pointers
    write(t, "pointer", "step-000001400-1765800000000000000\n")
    write(t, "err_pointer_path", "../../elsewhere\n")
    write(t, "err_pointer_absolute", "/etc\n")
    write(t, "err_pointer_dots", "..\n")


# --------------------------------------------------------------------- choreography library

# The choreography crate's MUSIC_DIM (BANDS + 3) and MOTION_DIM.
MUSIC_DIM = 11
MOTION_DIM = 6

LIBRARY_SKELETON = """HIERARCHY
ROOT Hips
{
\tOFFSET 0.000000 0.000000 0.000000
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Spine
\t{
\t\tOFFSET 0.000000 10.000000 0.000000
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0.000000 10.000000 0.000000
\t\t}
\t}
}
MOTION
Frames: 0
Frame Time: 0.04
"""


def npy(descr, shape, data, fortran=False, version=1, declared=None):
    """A .npy file as numpy writes it: the header padded to 64 bytes, then `data`."""
    dims = ", ".join(str(n) for n in shape) + ("," if len(shape) == 1 else "")
    header = f"{{'descr': '{descr}', 'fortran_order': {fortran}, 'shape': ({dims}), }}"
    prefix = 10 if version == 1 else 12
    header += " " * (63 - (prefix + len(header)) % 64) + "\n"
    length = len(header) if declared is None else declared
    size = struct.pack("<H", length) if version == 1 else struct.pack("<I", length)
    return b"\x93NUMPY" + bytes([version, 0]) + size + header.encode() + data


def library(frames=50, joints=2, units=3, metre=4, fps=25.0, edges=None, **changes):
    """A small library folder's three files, concatenated (the target splits them at the NumPy
    magic): one clip of `frames` frames, `units` one-beat units of 0.5 s in bars of `metre`."""
    unit_list = []
    for k in range(units):
        unit_list.append({
            "clip": 0, "start_s": 0.5 * k, "end_s": 0.5 * (k + 1),
            "beats_per_bar": metre, "bar_position": k % metre,
            "next": k + 1 if k + 1 < units else None,
            "music": [0.1 * (k + d) for d in range(MUSIC_DIM)],
            "motion": [1.0 + d for d in range(MOTION_DIM)],
            "displacement": [0.0, 10.0], "turn": 0.1 * k, "settled_ends": k % 3,
        })
    if edges is None:
        edges = [[{"to": (k + 1) % units, "distance": 1.0}, {"to": (k + 2) % units, "distance": 5.0}]
                 for k in range(units)]
    file = {
        "format": "choreo-choreography", "version": 1, "skeleton": LIBRARY_SKELETON,
        "fps": fps, "clips": [{"name": "a", "frames": frames}], "units": unit_list,
        "graph": {"edges": edges}, "graph_options": {"max_distance": 20.0, "max_edges": 24},
        "matcher": {
            "music": {"mean": [0.0] * MUSIC_DIM, "std": [1.0] * MUSIC_DIM},
            "motion": {"mean": [0.0] * MOTION_DIM, "std": [1.0] * MOTION_DIM},
            "ridge": [0.01 * i for i in range((MUSIC_DIM + 1) * MOTION_DIM)], "ridge_lambda": 1.0,
        },
        "floor": {"min": [-100.0, -100.0], "max": [100.0, 100.0]},
        "stats": {"units": units, "edges": 2 * units, "jumps": units, "reachable": 1.0,
                  "can_continue": 1.0, "largest_component": 1.0},
    }
    file.update(changes.pop("json", {}))
    rotations = b"".join(struct.pack("<3h", 3000 * ((f + j) % 5 - 2), 1000, -500)
                         for f in range(frames) for j in range(joints))
    root = b"".join(struct.pack("<3f", 2.0 * f, 90.0, 0.0) for f in range(frames))
    rotations_npy = changes.pop("rotations", None) or npy("<i2", (frames, joints, 3), rotations)
    root_npy = changes.pop("root", None) or npy("<f4", (frames, 3), root)
    return json.dumps(file).encode() + rotations_npy + root_npy


def library_seeds():
    t = "model_library"
    write(t, "minimal", library())
    write(t, "waltz", library(frames=80, units=6, metre=3))
    write(t, "dead_ends", library(edges=[[], [], []]))
    write(t, "err_header_4gib", library(rotations=npy("<i2", (50, 2, 3), b"", version=3,
                                                       declared=0xFFFFFFFF)))
    write(t, "err_fortran", library(rotations=npy("<i2", (50, 2, 3), bytes(600), fortran=True)))
    write(t, "err_fps", library(json={"fps": 1e-30}))
    write(t, "err_edge", library(edges=[[{"to": 7, "distance": 1.0}], [], []]))
    long_music = library()
    write(t, "err_music_length", long_music.replace(b'"music": [0.0,', b'"music": [0.0, 0.0,', 1))
    write(t, "err_short_root", library(root=npy("<f4", (50, 3), bytes(100))))


if __name__ == "__main__":
    bvh_seeds()
    audio_seeds()
    dataset_seeds()
    model_file_seeds()
    library_seeds()
    for target in sorted(os.listdir(CORPUS)):
        folder = os.path.join(CORPUS, target)
        files = os.listdir(folder)
        size = sum(os.path.getsize(os.path.join(folder, f)) for f in files)
        print(f"{target}: {len(files)} seeds, {size} bytes")
