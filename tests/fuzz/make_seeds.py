#!/usr/bin/env python3
"""Writes the binary and dataset seeds of the fuzz corpus (tests/fuzz/corpus/): small valid
and invalid map and keyframe payloads (track_outputs.cc, "VMMAP001", "VMKEYFR1"),
frame-feature payloads (frame_features.h, "VMFEATv1" v3) and containers (artifact.h). Text
seeds are files of their own in the corpus folders. Run from the repository root:
python3 tests/fuzz/make_seeds.py"""
import json
import os
import struct

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def write(harness, name, data):
    os.makedirs(os.path.join(ROOT, harness), exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(ROOT, harness, name), "wb") as f:
        f.write(data)


def fnv1a64(data):
    h = 1469598103934665603
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def container(magic, version, payload):
    return magic + struct.pack("<IQ", version, len(payload)) + payload + struct.pack("<Q", fnv1a64(payload))


def vec(fmt, values):
    return struct.pack("<Q", len(values)) + b"".join(struct.pack("<" + fmt, v) for v in values)


POSE = struct.pack("<7d", 0, 0, 0, 1, 0.1, 0.2, 0.3)  # qx qy qz qw tx ty tz
CAMERA = struct.pack("<2i4d5d", 8, 6, 10, 10, 4, 3, 0, 0, 0, 0, 0)


def map_payload(observations, keyframe_ids=(7, 9), descriptor_values=4):
    p = CAMERA + CAMERA + POSE + struct.pack("<Q", len(keyframe_ids))
    for i, kf in enumerate(keyframe_ids):
        p += struct.pack("<qid", kf, i, 1.0 + i) + POSE
        for _side in range(2):  # left, right ImageFeatures
            p += vec("d", [1.0, 2.0, 3.0, 4.0]) + struct.pack("<i", 2) + vec("f", [0.5] * descriptor_values)
    p += struct.pack("<Q", 1)
    p += struct.pack("<q3dq", 100, 0.5, 0.5, 2.0, keyframe_ids[0])
    p += vec("f", [0.25] * 4) + vec("B", [1, 2, 3, 4])
    p += struct.pack("<Q", len(observations))
    for kf, camera in observations:
        p += struct.pack("<qB2d", kf, camera, 1.0, 2.0)
    p += struct.pack("<B", 0)  # synthetic flag (v2)
    return p


MAP_VERSION = 2


write("map_binary", "valid_payload.bin", map_payload([(7, 0), (9, 0), (9, 1)]))
write("map_binary", "valid_file.bin", container(b"VMMAP001", MAP_VERSION, map_payload([(7, 0)])))
write("map_binary", "unknown_keyframe.bin", map_payload([(8, 0)]))
write("map_binary", "truncated.bin", map_payload([(7, 0)])[:-5])
write("map_binary", "trailing.bin", map_payload([(7, 0)]) + b"x")
write("map_binary", "descriptor_rows_mismatch.bin", map_payload([(7, 0)], descriptor_values=3))
write("map_binary", "bad_checksum_file.bin",
      container(b"VMMAP001", MAP_VERSION, map_payload([]))[:-1] + b"\0")


def keyframes_payload(count, records=None):
    p = struct.pack("<Q", count)
    for i in range(count if records is None else records):
        p += struct.pack("<qid", 7 + 2 * i, 3 * i, 0.5 * i) + POSE
    return p


KEYFRAMES_VERSION = 2
write("keyframes_binary", "valid_payload.bin", keyframes_payload(3))
write("keyframes_binary", "valid_empty_payload.bin", keyframes_payload(0))
write("keyframes_binary", "valid_file.bin", container(b"VMKEYFR1", KEYFRAMES_VERSION, keyframes_payload(2)))
write("keyframes_binary", "truncated.bin", keyframes_payload(2)[:-3])
write("keyframes_binary", "trailing.bin", keyframes_payload(1) + b"x")
write("keyframes_binary", "huge_count.bin", keyframes_payload(2**62, records=1))
write("keyframes_binary", "v1_file.bin", container(b"VMKEYFR1", 1, keyframes_payload(1)))


def camera_features(n_surf, n_corners, patch_size=2, corner_dims=64, surf_dims=64, patches=True):
    c = struct.pack("<HHiI", 8, 6, patch_size, n_corners)
    c += vec("H", [3] * n_corners) + vec("H", [2] * n_corners) + vec("B", [0] * n_corners) + vec("f", [10.0] * n_corners)
    c += vec("B", [7] * (n_corners * patch_size * patch_size if patches else 0))
    c += struct.pack("<i", corner_dims)
    if corner_dims:
        c += vec("f", [0.2] * (n_corners * corner_dims))
    c += struct.pack("<I", n_surf)
    for i in range(n_surf):
        c += struct.pack("<6f3b", 1.0 + i, 2.0, 9.0, 1.2, 0.0, 500.0, 1, 0, 1)
    c += struct.pack("<i", surf_dims if n_surf else 0)
    c += vec("f", [0.1] * (n_surf * (surf_dims if n_surf else 0)))
    return c


def frame_payload(left, right):
    return struct.pack("<id", 3, 0.3) + left + right


FEAT_VERSION = 3
write("frame_features", "valid_payload.bin", frame_payload(camera_features(2, 1), camera_features(1, 2, corner_dims=0)))
write("frame_features", "corners_only_payload.bin",
      frame_payload(camera_features(0, 3, corner_dims=0, patches=False), camera_features(0, 2, corner_dims=0, patches=False)))
write("frame_features", "empty_payload.bin", frame_payload(camera_features(0, 0, corner_dims=0), camera_features(0, 0, corner_dims=0)))
write("frame_features", "valid_file.bin",
      container(b"VMFEATv1", FEAT_VERSION, frame_payload(camera_features(1, 0, corner_dims=0), camera_features(0, 1))))
write("frame_features", "wrong_version_file.bin",
      container(b"VMFEATv1", 2, frame_payload(camera_features(0, 0, corner_dims=0), camera_features(0, 0, corner_dims=0))))
write("frame_features", "bad_descriptor_size.bin", frame_payload(camera_features(1, 0, surf_dims=3), camera_features(0, 0)))
level_at = 12 + 12 + 3 * 8 + 2 + 2  # frame and camera headers, two 1-value vec<uint16>, a count
good = frame_payload(camera_features(0, 1, corner_dims=0), camera_features(0, 0))
write("frame_features", "bad_corner_level.bin", good[:level_at] + b"\x20" + good[level_at + 1:])
write("frame_features", "crash-huge_surf_count.bin",
      struct.pack("<idHHiI", 0, 0.0, 8, 6, 2, 0) + struct.pack("<5Q", 0, 0, 0, 0, 0) + struct.pack("<iI", 0, 40_000_000))
write("frame_features", "crash-huge_corner_count.bin", struct.pack("<idHHiI", 0, 0.0, 8, 6, 2, 40_000_000))

# Containers of the artifact_container harness ("VMTEST01" v1); its payload is a tape of
# (selector byte, value) read with ByteReader.
tape = b"\x00" + vec("d", [1.0, 2.0]) + b"\x01" + vec("f", [3.0]) + b"\x02" + struct.pack("<Q", 3) + b"abc" + b"\x03" + struct.pack("<q", -1)
write("artifact_container", "valid.bin", container(b"VMTEST01", 1, tape))
write("artifact_container", "empty_payload.bin", container(b"VMTEST01", 1, b""))
write("artifact_container", "wrong_magic.bin", container(b"VMTEST02", 1, tape))
write("artifact_container", "wrong_version.bin", container(b"VMTEST01", 2, tape))
write("artifact_container", "size_too_large.bin", b"VMTEST01" + struct.pack("<IQ", 1, 1 << 62) + b"\0" * 8)
write("artifact_container", "vector_count_overflow.bin",
      container(b"VMTEST01", 1, b"\x00" + struct.pack("<Q", (1 << 64) - 1)))
write("artifact_container", "short.bin", b"VMTEST01\x01\0\0\0")

# Descriptors for the descriptor harness (beside the tiny "rawseeds" and "kitti" datasets).
calibration = {
    "image_size": [8, 6],
    "fc_left": [10, 10], "cc_left": [4, 3], "kc_left": [0, 0, 0, 0, 0], "alpha_c_left": 0.0,
    "fc_right": [10, 10], "cc_right": [4, 3], "kc_right": [0, 0, 0, 0],
    "om": [0, 0, 0], "T": [-0.1, 0, 0], "T_unit": "m",
    "robot_from_left": {"translation": [0, 0, 1], "quaternion_xyzw": [0.5, -0.5, 0.5, -0.5]},
    "rectified": False,
}
rawseeds = {"name": "tiny", "reader": "rawseeds", "root": "${VISMAP_DATA}/rawseeds", "prefix": "P",
            "image_list": "folder", "pair_tolerance_s": 0.01, "verify_images": True,
            "odometry": {"path": "", "mirror_y": True}, "ground_truth": {"path": "", "format": "rawseeds"},
            "calibration": calibration, "segment": "first",
            "segments": {"first": {"first_frame": 0, "last_frame": 0, "step": 1, "comment": "c"},
                         "window": {"t_start": 0.5, "t_end": 1.05}}}
write("descriptor", "rawseeds_valid.json", json.dumps(rawseeds, indent=1))
write("descriptor", "rawseeds_relative_root.json",
      json.dumps(dict(rawseeds, root="rawseeds", segment="window", extra_files={"world": "w.json"})))
write("descriptor", "rawseeds_no_calibration.json", json.dumps({k: v for k, v in rawseeds.items() if k != "calibration"}))
write("descriptor", "rawseeds_unknown_segment.json", json.dumps(dict(rawseeds, segment="nope")))
write("descriptor", "rawseeds_bad_quaternion.json", json.dumps(dict(
    rawseeds, calibration=dict(calibration, robot_from_left={"quaternion_xyzw": [1, 1, 0, 0]}))))
write("descriptor", "kitti_valid.json", json.dumps({"reader": "kitti", "root": "kitti", "rate_hz": 10.0, "times": "",
                                                    "ground_truth": "", "verify_images": True,
                                                    "robot_from_left": {"translation": [0, 0, 1.65]},
                                                    "segments": {"a": {"first_frame": 1}}, "segment": "a"}))
write("descriptor", "kitti_missing_root.json", json.dumps({"reader": "kitti", "root": "nowhere"}))
write("descriptor", "unknown_reader.json", json.dumps({"reader": "tum"}))
write("descriptor", "crash-number_overflow.json", '{"reader": "kitti", "root": "kitti", "rate_hz": 1e999}')

# rawseeds_files: first byte = which session file (rawseeds_files_fuzz.cc).
write("rawseeds_files", "odometry_valid.bin", b"\x00" + b"1.0,0,0,0,0.0,0.0,0.0\n1.05,0,0,0,0.01,0.0,0.001\n")
write("rawseeds_files", "odometry_unsorted.bin", b"\x00" + b"1.0,0,0,0,0,0,0\n0.9,0,0,0,0,0,0\n")
write("rawseeds_files", "odometry_bz2_garbage.bin", b"\x01" + b"BZh91AY&SY")
write("rawseeds_files", "gt_extended_valid.bin", b"\x02" + b"1.0, 0, 0, 0\n1.1, 0.1, 0, 0.1\n")
write("rawseeds_files", "groundtruth_duplicate.bin", b"\x03" + b"1.0,0,0,0,1,0,0,0,1,0,0,0,1\n1.0,0,0,0,1,0,0,0,1,0,0,0,1\n")
write("rawseeds_files", "lst_valid.bin", b"\x04" + b"SVS_L_1.000000.png\r\nSVS_L/SVS_L_1.100000.png\n")
write("rawseeds_files", "lst_bad_name.bin", b"\x04" + b"SVS_L_1.png\n")
write("rawseeds_files", "lst_unsorted.bin", b"\x04" + b"SVS_L_1.100000.png\nSVS_L_1.000000.png\n")
write("rawseeds_files", "csv_list_valid.bin", b"\x05" + b"1.000000\n1.100000\n")

# kitti_files: first byte = which sequence file (kitti_files_fuzz.cc).
write("kitti_files", "calib_valid.bin", b"\x00" + b"P0: 10 0 4 0 0 10 3 0 0 0 1 0\nP1: 10 0 4 -5 0 10 3 0 0 0 1 0\nR0: 1 0 0 0 1 0 0 0 1\n")
write("kitti_files", "calib_no_p1.bin", b"\x00" + b"P0: 10 0 4 0 0 10 3 0 0 0 1 0\n")
write("kitti_files", "calib_bad_number.bin", b"\x00" + b"P0: 10 0 4 0 0 x 3 0 0 0 1 0\n")
write("kitti_files", "calib_left_baseline.bin", b"\x00" + b"P0: 10 0 4 0 0 10 3 0 0 0 1 0\nP1: 10 0 4 5 0 10 3 0 0 0 1 0\n")
write("kitti_files", "times_valid.bin", b"\x01" + b"0.0\n0.1\n")
write("kitti_files", "times_short.bin", b"\x01" + b"0.0\n")
write("kitti_files", "poses_valid.bin", b"\x02" + b"1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0.5 0 1 0 0 0 0 1 0\n")
write("kitti_files", "poses_short.bin", b"\x02" + b"1 0 0 0 0 1 0 0 0 0 1 0\n")

# Reproducers of fixed findings (docs/fuzzing.md, "Findings and fixes"): each must now be a
# clean InputError rejection.
write("map_binary", "crash-duplicate_observation.bin", map_payload([(7, 0), (7, 0)]))
write("rawseeds_files", "crash-stamp_out_of_double_range.bin", b"\x04SVS_L_" + b"9" * 400 + b".0.png\n")
write("rawseeds_files", "crash-usec_out_of_double_range.bin", b"\x04SVS_L_1." + b"9" * 400 + b".png\n")
