#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets (tests/fuzz/corpus/<target>/seed-*): small valid inputs of
every reader and nasty ones each reader must refuse with a clear error. Python's standard library only.
Inputs the fuzzers found crashes with are kept beside them as crash-* files (written by hand, never
overwritten here). The JPEG and TIFF image seeds were written once by OpenCV (cv::imwrite) and are kept as files.

Run: python3 tests/fuzz/make_seed_corpus.py"""
import json
import os
import struct
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def put(target, name, data):
    d = os.path.join(ROOT, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, "seed-" + name), "wb") as f:
        f.write(data)


# ---------------------------------------------------------------- PLY
def ply_ascii():
    return ("ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 4\nproperty float x\nproperty float y\n"
            "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nelement face 2\n"
            "property list uchar int vertex_indices\nend_header\n"
            "0 0 0 0 0 100\n1 0 0 0 0 100\n1 1 0 0 0 200\n0 1 0 0 0 200\n3 0 1 2\n3 0 2 3\n")


def ply_binary(labels=True, count=None, truncate=0):
    n = 3
    head = ("ply\r\nformat binary_little_endian 1.0\r\nelement vertex %d\r\nproperty double x\r\nproperty double y\r\n"
            "property double z\r\n" % (count if count is not None else n))
    if labels:
        head += "property int plane_id\r\n"
    head += "element face 1\r\nproperty list uchar uint vertex_index\r\nelement extra 1\r\nproperty short s\r\nend_header\r\n"
    body = b""
    for i in range(n):
        body += struct.pack("<ddd", float(i), float(i * i), 0.5)
        if labels:
            body += struct.pack("<i", i - 1)
    body += struct.pack("<BIII", 3, 0, 1, 2) + struct.pack("<h", -7)
    data = head.encode() + body
    return data[:len(data) - truncate] if truncate else data


put("ply", "ascii-colours", ply_ascii())
put("ply", "binary-labels", ply_binary())
put("ply", "binary-truncated", ply_binary(truncate=5))
put("ply", "binary-huge-count", ply_binary(count=4000000000))
put("ply", "no-vertex", "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n")
put("ply", "big-endian", "ply\nformat binary_big_endian 1.0\nelement vertex 0\nproperty float x\nend_header\n")
put("ply", "face-out-of-range", ply_ascii().replace("3 0 2 3\n", "3 0 2 9\n"))
put("ply", "quad-fan", ply_ascii().replace("element face 2", "element face 1").replace("3 0 1 2\n3 0 2 3\n", "4 0 1 2 3\n"))
put("ply", "float-colours", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
    "property float r\nproperty float g\nproperty float b\nend_header\n0 0 0 0.5 1.5 -2\n")

# ---------------------------------------------------------------- safetensors
def safetensors(entries, metadata=None, pad=True, data=b"", header_len=None):
    header = dict(entries)
    if metadata is not None:
        header["__metadata__"] = metadata
    text = json.dumps(header, separators=(",", ":")).encode()
    if pad:
        text += b" " * ((8 - len(text) % 8) % 8)
    n = len(text) if header_len is None else header_len
    return struct.pack("<Q", n) + text + data


f32 = struct.pack("<4f", 1.0, -2.5, 3.0e38, 0.0)
put("safetensors", "f32", safetensors({"w": {"dtype": "F32", "shape": [2, 2], "data_offsets": [0, 16]}},
                                      {"format": "uniplane-checkpoint", "step": "3", "config": "{}"}, data=f32))
mixed = struct.pack("<2e", 1.0, -65504.0) + struct.pack("<2H", 0x3F80, 0x7F80) + struct.pack("<q", -5) + \
    bytes([0, 1]) + struct.pack("<d", 1e300)
put("safetensors", "mixed", safetensors({
    "a.f16": {"dtype": "F16", "shape": [2], "data_offsets": [0, 4]},
    "b.bf16": {"dtype": "BF16", "shape": [2], "data_offsets": [4, 8]},
    "c.i64": {"dtype": "I64", "shape": [1], "data_offsets": [8, 16]},
    "d.bool": {"dtype": "BOOL", "shape": [2], "data_offsets": [16, 18]},
    "e.f64": {"dtype": "F64", "shape": [], "data_offsets": [18, 26]},
    "f.empty": {"dtype": "U8", "shape": [0, 3], "data_offsets": [26, 26]}}, data=mixed))
put("safetensors", "integers", safetensors({
    "u64": {"dtype": "U64", "shape": [1], "data_offsets": [0, 8]},
    "i32": {"dtype": "I32", "shape": [1], "data_offsets": [8, 12]},
    "u16": {"dtype": "U16", "shape": [1], "data_offsets": [12, 14]},
    "i8": {"dtype": "I8", "shape": [2], "data_offsets": [14, 16]}},
    data=struct.pack("<QiHbb", 2**64 - 1, -2**31, 65535, -128, 127)))
put("safetensors", "overlap", safetensors({"a": {"dtype": "U8", "shape": [4], "data_offsets": [0, 4]},
                                           "b": {"dtype": "U8", "shape": [4], "data_offsets": [2, 6]}}, data=b"x" * 6))
put("safetensors", "f8", safetensors({"a": {"dtype": "F8_E4M3", "shape": [1], "data_offsets": [0, 1]}}, data=b"\0"))
put("safetensors", "header-too-long", safetensors({}, header_len=1 << 40))
put("safetensors", "truncated", safetensors({"w": {"dtype": "F32", "shape": [2, 2], "data_offsets": [0, 16]}},
                                            data=f32[:10]))
put("safetensors", "short", b"\x05\0\0")

# ---------------------------------------------------------------- pose, intrinsics
put("pose", "identity", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n")
put("pose", "rotated", "# camera to world\n0.0 -1.0 0.0 0.25\r\n1.0 0.0 0.0 -1.5\r\n0 0 1 1e-3\r\n0 0 0 1\r\n")
put("pose", "scannet-invalid", "-inf -inf -inf -inf\n-inf -inf -inf -inf\n-inf -inf -inf -inf\n-inf -inf -inf -inf\n")
put("pose", "scaled", "2 0 0 0\n0 2 0 0\n0 0 2 0\n0 0 0 1\n")
put("pose", "reflection", "-1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n")
put("pose", "fifteen", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0\n")
put("pose", "not-a-number", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 one\n")
put("pose", "nan", "nan 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n")
put("intrinsics", "3x3", "577.87 0 319.5\n0 577.87 239.5\n0 0 1\n")
put("intrinsics", "4x4", "577.87 0 319.5 0\n0 577.87 239.5 0\n0 0 1 0\n0 0 0 1\n")
put("intrinsics", "fx-fy-cx-cy", "525 525 319.5 239.5")
put("intrinsics", "off-centre", "525 525 20 239.5\n")
put("intrinsics", "negative-f", "-525 525 319.5 239.5\n")
put("intrinsics", "bad-bottom", "500 0 320\n0 500 240\n0 1 1\n")
put("intrinsics", "five", "1 2 3 4 5\n")

# ---------------------------------------------------------------- TUM (rgb.txt %% depth.txt %% groundtruth.txt)
rgb = "# color images\n1305031102.175304 rgb/1305031102.175304.png\n1305031102.211214 rgb/1305031102.211214.png\n"
depth = "# depth maps\n1305031102.160407 depth/1305031102.160407.png\n1305031102.226738 depth/1305031102.226738.png\n"
gt = ("# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
      "1305031102.1758 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\n"
      "1305031102.2108 1.3303 0.6256 1.6464 0.6579 0.6161 -0.2932 -0.3189\n")
put("tum", "fr1", rgb + "%%\n" + depth + "%%\n" + gt)
put("tum", "no-depth", rgb + "%%\n%%\n" + gt)
put("tum", "far-in-time", rgb + "%%\n" + depth + "%%\n" + gt.replace("1305031102.1758", "1305031109.1758"))
put("tum", "bad-quaternion", rgb + "%%\n" + depth + "%%\n" + gt.replace("-0.3248", "3.0"))
put("tum", "three-fields", rgb + " extra\n%%\n" + depth + "%%\n" + gt)
put("tum", "only-rgb", rgb)

# ---------------------------------------------------------------- planes.json
planes = {"format": "uniplane-planes", "version": 1, "plane_count": 2, "planes": [
    {"id": 0, "normal": [0, 0, 1], "offset": 0.0, "area": 6.0, "centroid": [1.5, 1, 0],
     "polygons": [[[0, 0, 0], [3, 0, 0], [3, 2, 0], [0, 2, 0]]], "color": [10, 200, 30], "textured": False,
     "score": 0.9, "fragments": [0, 2], "frames": [1, 5, 9]},
    {"id": 300, "normal": [-1, 0, 0], "offset": 3.0, "polygons": [[[3, 0.5, 0.5], [3, 1.5, 0.5], [3, 1.0, 1.5]]]}]}
put("planes_json", "two-planes", json.dumps(planes, indent=1))
concave = dict(planes)
concave["planes"] = [{"id": 4, "normal": [0, 1, 0], "offset": -1.0, "polygons": [
    [[0, 1, 0], [4, 1, 0], [4, 1, 3], [3, 1, 3], [3, 1, 1], [1, 1, 1], [1, 1, 3], [0, 1, 3]]]}]
put("planes_json", "concave", json.dumps(concave))
put("planes_json", "duplicate-id", json.dumps({"planes": [planes["planes"][1], planes["planes"][1]]}))
put("planes_json", "unnormalised", json.dumps({"planes": [{"id": 1, "normal": [0, 0, 2], "offset": 0}]}))
put("planes_json", "no-planes", '{"format": "uniplane-planes"}')
put("planes_json", "not-json", '{"planes": [ {"id": 1, ')

# ---------------------------------------------------------------- JSON configs
fragments = {"keyframe_min_angle_deg": 15.0, "keyframe_min_distance_m": 0.1, "views_per_fragment": 9,
             "keep_partial_tail": True, "first_frame_after_fragment_is_keyframe": True,
             "volume_voxels": [48, 48, 48], "voxel_size_m": 0.08, "frustum_depth_m": 3.0,
             "volume_floor_z_m": -0.2, "snap_voxels": 8, "grid_origin_m": [0, 0, 0]}
put("config_json", "fragments", json.dumps(fragments))
pipeline = {"backbone": {"alpha": 0.5, "bn_momentum": 0.0003, "height": 96, "width": 128},
            "volume": {"widths": [16, 32, 64, 48, 48], "ratios": [1.0, 0.5, 0.5], "input_channels": [82, 98, 58],
                       "norm_groups": 8, "norm_eps": 1e-5, "point_branch": True, "embedding_channels": 16,
                       "head_hidden": 0},
            "decoder": {"hidden": 64, "heads": 4, "layers": 3, "queries": 24, "ffn": 128, "embedding_channels": 16,
                        "key_threshold": 0.5, "key_cap": 8192, "key_cap_rule": "top_occupancy",
                        "position_temperature": 10000, "norm_eps": 1e-5, "masked_attention": True,
                        "plane_code": False},
            "fragments": fragments, "training": {"command": "uniplane train"}}
put("config_json", "pipeline", json.dumps(pipeline, indent=2))
put("config_json", "volume", json.dumps(pipeline["volume"]))
put("config_json", "decoder", json.dumps(pipeline["decoder"]))
train = {"model": "cpu", "steps": 1200, "lr": 5e-4, "warmup_steps": 50, "final_lr_fraction": 0.05,
         "weight_decay": 1e-4, "clip_norm": 5.0, "caps": [4096, 8192, 16384], "keep_by_truth": False,
         "train_key_threshold": 0.05, "pair_fraction": 0.25, "log_every": 10, "checkpoint_every": 100,
         "validate_every": 400, "seed": 7,
         "augment": {"enabled": True, "max_yaw_deg": 180, "max_shift_m": 1, "brightness": 0.2, "contrast": 0.2,
                     "saturation": 0.2},
         "loss": {"occupancy": 1, "occupancy_pos_factor": 1.5, "normal": 1, "offset": 1, "center": 0.2,
                  "class": 2, "mask": 5, "dice": 5, "no_object": 0.1, "match_samples": 4096}}
put("config_json", "train", json.dumps(train, indent=1))
data = {"train_seed": 1000000, "train_scenes": 1000000, "scene_frames": 240, "val_seed": 900000, "val_scenes": 5,
        "val_frames": 120, "val_width": 320, "val_height": 240, "photos": True,
        "real": [{"scene": "../shared/data/7scenes-redkitchen-50", "gt": "out/gt"}], "real_fraction": 0.3}
put("config_json", "data", json.dumps(data))
put("config_json", "run", json.dumps({"train": dict(train, model=pipeline), "data": data,
                                      "command": "uniplane train --config cpu", "init": ""}))
put("config_json", "val-in-train-range", json.dumps(dict(data, val_seed=1000001)))
put("config_json", "unknown-field", '{"steps": 10, "stpes": 11}')
put("config_json", "wrong-types", '{"hidden": "64", "alpha": true, "views_per_fragment": 9.5, "steps": -1}')
put("config_json", "not-json", '{"widths": [1, 2,')

# ---------------------------------------------------------------- manifests (folders a/ and b/ exist)
put("manifest", "batch", "# name scene [gt]\nkitchen a b\nhall b\n\n  office\ta   # tab separated\n")
put("manifest", "eval", "a b\nnamed a b\n")
put("manifest", "bad-name", ".hidden a\n")
put("manifest", "missing-folder", "x a nowhere\n")
put("manifest", "duplicate", "s a\ns b\n")
put("manifest", "four-fields", "s a b c\r\n")
put("manifest", "empty", "# nothing\n")
put("manifest", "shard", "1/4")
put("manifest", "shard-bad", "4/4")


# ---------------------------------------------------------------- images (PNG by hand; JPEG kept as files)
def png(width, height, bit_depth, colour_type, rows, interlace=0):
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, interlace)
    raw = b"".join(b"\0" + r for r in rows)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


rgb_rows = [b"".join(bytes((x * 40 % 256, y * 60 % 256, 128)) for x in range(6)) for y in range(4)]
put("image", "rgb8.png", png(6, 4, 8, 2, rgb_rows))
depth_rows = [b"".join(struct.pack(">H", (0 if x == 0 else 1000 + 500 * x + 100 * y) if x != 5 else 65535)
                       for x in range(6)) for y in range(4)]
put("image", "depth16.png", png(6, 4, 16, 0, depth_rows))
put("image", "gray8.png", png(3, 3, 8, 0, [bytes((0, 100, 255))] * 3))
put("image", "rgba16.png", png(2, 2, 16, 6, [b"\x12\x34" * 8] * 2))
put("image", "truncated.png", png(6, 4, 8, 2, rgb_rows)[:40])
put("image", "huge-header.png", png(60000, 60000, 8, 2, [b"\0\0\0"]))
put("image", "not-an-image", "P3 this is not a picture\n")

print("seed corpora written under", ROOT)
