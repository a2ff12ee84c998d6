#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz/corpus/ (small valid and near-valid inputs) and the
reproducers of tests/fuzz/known/.

  tests/fuzz/make_seeds.py SYNTH_ROOT STORE_DIR

SYNTH_ROOT is a tiny synthetic world (`rio10 synth --out ROOT --scenes 1 --rescans 2 --frames 3
--width 32`), STORE_DIR holds val.store and train_zstd.store packed from it with
`rio10 pack-depth` (lz4 and --codec zstd). Everything else is written here by hand.

  tests/fuzz/make_seeds.py --server-requests

writes only corpus/server_request/ (HTTP connections; they need no synthetic world).

  tests/fuzz/make_seeds.py --image-decode

writes only corpus/image_decode/ (PNGs by hand, JPEGs through libturbojpeg.so.0 by ctypes).
"""
import ctypes
import gzip
import json
import os
import struct
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def put(kind, target, name, data):
    folder = os.path.join(HERE, kind, target)
    os.makedirs(folder, exist_ok=True)
    if isinstance(data, str):
        data = data.encode("utf-8")
    with open(os.path.join(folder, name), "wb") as out:
        out.write(data)


def seed(target, name, data):
    put("corpus", target, name, data)


def known(target, name, data):
    put("known", target, name, data)


def fixed(target, name, data):
    put("crashes", target, name, data)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def png_chunk(kind, body):
    return (struct.pack(">I", len(body)) + kind + body +
            struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF))


def png(width, height, bit_depth, colour_type, rows, extra=b"", interlace=0):
    """A PNG from raw rows (filter byte 0 prepended here); `extra`: chunks before IDAT."""
    raw = b"".join(b"\x00" + row for row in rows)
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, interlace)
    return (b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", ihdr) + extra +
            png_chunk(b"IDAT", zlib.compress(raw)) + png_chunk(b"IEND", b""))


def turbojpeg(width, height, subsampling, quality, flags):
    """A JPEG of a gradient through libjpeg-turbo's TurboJPEG API (TJPF_RGB input)."""
    lib = ctypes.CDLL("libturbojpeg.so.0")
    lib.tjInitCompress.restype = ctypes.c_void_p
    handle = ctypes.c_void_p(lib.tjInitCompress())
    rgb = bytes((x * 255 // width, y * 255 // height, (x * y) & 0xFF)[c]
                for y in range(height) for x in range(width) for c in range(3))
    out = ctypes.POINTER(ctypes.c_ubyte)()
    size = ctypes.c_ulong(0)
    lib.tjCompress2(handle, rgb, width, 0, height, 0, ctypes.byref(out), ctypes.byref(size),
                    subsampling, quality, flags)
    data = ctypes.string_at(out, size.value)
    lib.tjFree(out)
    lib.tjDestroy(handle)
    return data


def pose_files(synth):
    gt = read(os.path.join(synth + ".hidden", "val_gt.txt")).decode()
    lines = [l for l in gt.splitlines() if l and not l.startswith("#")]
    seed("pose_file", "camera_to_world.txt", gt)
    with_conf = "\n".join(l + " 0.%d" % (i + 5) for i, l in enumerate(lines)) + "\n"
    seed("pose_file", "confidence.txt", with_conf)
    seed("pose_file", "bom_crlf_no_final_newline.txt",
         "\ufeff" + "\r\n".join(lines))
    seed("pose_file", "gzip.txt.gz", gzip.compress(gt.encode(), mtime=0))
    seed("pose_file", "kapture.txt",
         "# timestamp, device_id, qw, qx, qy, qz, tx, ty, tz\n"
         "0, seq01_02, 1, 0, 0, 0, 0.5, 1, 2\n"
         "1, seq01_02, 0.7071068, 0, 0.7071068, 0, -0.25, 0, 3.5\n"
         "2, seq01_02, 0.5, 0.5, 0.5, 0.5, 1e-3, 2, -1\n")
    seed("pose_file", "problems.txt",
         "# every kind of problem\n"
         "seq01_02/frame-000000 1 0 0 0 0 0\n"
         "seq01_02/frame-000001 1 0 0 0 x 0 0\n"
         "seq1_2/frame-1 1 0 0 0 0 0 0\n"
         "seq01_02/frame-000002 1 0 0 0 0 0 0 -1\n"
         "seq01_02/frame-000003 1.01 0 0 0 0 0 0\n"
         "seq01_02/frame-000004 0.1 0 0 0 0 0 0\n"
         "seq01_02/frame-000005 nan 0 0 0 0 0 0\n"
         "seq01_02/frame-000006 1 0 0 0 inf 0 0\n"
         "seq01_02/frame-000007 1 0 0 0 0 0 0\n"
         "seq01_02/frame-000007 1 0 0 0 0 0 0\n"
         "seq09_05/frame-000000 1 0 0 0 0 0 0\n"
         "seq01_02/frame-999999 1 0 0 0 0 0 0\n"
         "seq02_02/frame-000000\t1\t0\t0\t0\t0\t0\t0\t0.5\n")
    seed("pose_file", "inverted.txt",
         "".join("seq01_02/frame-%06d 1 0 0 0 %g -1 -2\n" % (i, -0.5 * i) for i in range(10)))
    seed("pose_file", "utf8_text.txt", "seq01_02/frame-000000 1 0 0 0 0 0 0 # caf\u00e9 \u2713\n"
         "caf\u00e9 1 0 0 0 0 0 0\n")
    seed("pose_file", "empty.txt", "")
    # Overlong UTF-8 (E0 80 AF is '/' in three bytes) and a UTF-16 surrogate (ED A0 80) in
    # lines that the report quotes.
    fixed("pose_file", "overlong_utf8.txt", b"seq01_02\xe0\x80\xafframe-000000 1 0 0 0 0 0 0\n")
    fixed("pose_file", "surrogate_utf8.txt", b"seq01_02/frame-000000 1 0 0 0 \xed\xa0\x80 0 0\n")


def uploads(synth):
    gt = read(os.path.join(synth + ".hidden", "val_gt.txt"))
    seed("upload", "plain.txt", gt)
    seed("upload", "gzip.txt.gz", gzip.compress(gt, mtime=0))
    seed("upload", "two_members.txt.gz",
         gzip.compress(gt[:100], mtime=0) + gzip.compress(gt[100:], mtime=0))
    seed("upload", "truncated.txt.gz", gzip.compress(gt, mtime=0)[:-12])
    seed("upload", "zeros.gz", gzip.compress(b"\x00" * 65536, mtime=0, compresslevel=9))
    seed("upload", "magic_only.gz", b"\x1f\x8b")


def errors_files():
    seed("errors_file", "ours.txt",
         "seq01_02/frame-000000 0.012345678901234567 1.0000000000000002 0.1\n"
         "seq01_02/frame-000001 2 0 nan\n"
         "seq01_02/frame-000002 inf 180 1\n")
    seed("errors_file", "official_header.txt",
         "# official\nframe dt dr dcre\nseq01_02/frame-000003 0.1 2 0.3\n"
         "seq02_02/frame-000010\t1e-3\t0.5\t0.05\n")
    seed("errors_file", "problems.txt",
         "seq01_02/frame-000003 0.1 2\nseq01_02/frame-000003 0.1 2 x\n"
         "seq01_02/frame-000003 0.1 2 0.3\nseq01_02/frame-000003 0.1 2 0.3\n")


def stats_tables():
    header = "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n"
    seed("stats_table", "stats.txt", header +
         "seq02_02/frame-000000\t0.123\t0.81\t0.05\t11.319\t40.5\t3.2\t120.0\n"
         "seq02_02/frame-000001\tnan\t-inf\t0\t0\t1e300\t0.0\t5\n"
         "seq01_02/frame-000007  0.5 0.5 0.5 0.5 0.5 0.5 0.5\n")
    seed("stats_table", "bad_header.txt", header.replace("VoL", "VOL") +
         "seq02_02/frame-000000\t0.123\t0.81\t0.05\t11.319\t40.5\t3.2\t120.0\n")
    seed("stats_table", "problems.txt", header +
         "seq02_02/frame-000000\t0.123\t0.81\n"
         "seq02_02/frame-00000x\t0.123\t0.81\t0.05\t11.319\t40.5\t3.2\t120.0\n"
         "seq02_02/frame-000000\t0.123\tabc\t0.05\t11.319\t40.5\t3.2\t120.0\n"
         "seq02_02/frame-000001\t0.123\t0.81\t0.05\t11.319\t40.5\t3.2\t120.0\n"
         "seq02_02/frame-000001\t0.123\t0.81\t0.05\t11.319\t40.5\t3.2\t120.0\n")


def intrinsics(synth):
    seed("intrinsics", "synth.txt", read(os.path.join(synth, "intrinsics.txt")))
    official = read(os.path.join(HERE, "..", "..", "eval", "dataset", "benchmark_data",
                                 "intrinsics.txt"))
    seed("intrinsics", "official_head.txt", b"\n".join(official.splitlines()[:8]) + b"\n")
    seed("intrinsics", "problems.txt",
         "seq01_01 756 756 270\nseq01_01 756 756 270 492\nseq01_01 756 756 270 492\n"
         "seq1_1 1 1 1 1\nseq02_01 -1 nan 1e999 x\n# comment\n\n")


def pose_matrices(synth):
    seq = os.path.join(synth, "seq01", "seq01_01")
    for index in range(2):
        name = "frame-%06d.pose.txt" % index
        seed("pose_matrix", name, read(os.path.join(seq, name)))
    seed("pose_matrix", "identity.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n")
    seed("pose_matrix", "bad_last_row.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n")
    seed("pose_matrix", "not_orthonormal.txt", "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n")
    seed("pose_matrix", "short.txt", "1 0 0 0\n0 1 0 0\n0 0 1\n")
    seed("pose_matrix", "nan.txt", "nan 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n")


def matrix(tx, ty):
    return [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, tx, ty, 0, 1]


def scene_graphs():
    objects = {"scans": [
        {"scan": "seq01_01", "objects": [
            {"id": "1", "label": "floor", "global_id": "2", "symmetry": 0},
            {"id": "2", "label": "chair", "global_id": "5"},
            {"id": "3", "label": "table", "global_id": "7"}]},
        {"scan": "seq01_02", "objects": [
            {"id": "1", "label": "floor"}, {"id": "2", "label": "chair"}]}]}
    relationships = {"scans": [
        {"scan": "seq01_01", "relationships": [[2, 1, 15, "standing on"], ["3", "1", 15,
                                                                            "standing on"],
                                               [2, 3, 3, "close by"]]},
        {"scan": "seq01_02", "relationships": [[2, 1, 15, "standing on"]]}]}
    sep = b"\x00"
    seed("scene_graph", "valid.json",
         json.dumps(objects).encode() + sep + json.dumps(relationships).encode())
    seed("scene_graph", "no_relationships.json", json.dumps(objects).encode() + sep + b"{}")
    bad = json.loads(json.dumps(relationships))
    bad["scans"][0]["relationships"].append([9, 1, 2, "unknown object"])
    bad["scans"].append({"scan": "seq07_07", "relationships": []})
    seed("scene_graph", "bad_relationships.json",
         json.dumps(objects).encode() + sep + json.dumps(bad).encode())
    dup = json.loads(json.dumps(objects))
    dup["scans"][0]["objects"].append({"id": "1", "label": 12})
    dup["scans"].append({"scan": "seq01_01", "objects": []})
    seed("scene_graph", "duplicates.json", json.dumps(dup).encode() + sep + b'{"scans": []}')


def annotations(synth):
    scenes = json.loads(read(os.path.join(synth, "3RScan.json")))
    scene = scenes[0]
    scene["ambiguity"] = scene["ambiguity"][:1]
    scene["ambiguity"][0] = scene["ambiguity"][0][:2]
    for rescan in scene["scans"]:
        rescan["rigid"] = rescan.get("rigid", [])[:3]
    seed("object_annotations", "synth.json", json.dumps(scenes))
    seed("object_annotations", "minimal.json", json.dumps([
        {"reference": "ref-scan", "type": "validation", "ambiguity": [],
         "scans": [{"reference": "rescan-1", "transform": matrix(0, 0),
                    "rigid": [{"instance_reference": 35, "instance_rescan": "35",
                               "symmetry": 2, "transform": matrix(0.25, 0.5)}],
                    "removed": [3], "nonrigid": [4]}]}]))
    row_major = [1, 0, 0, 0.25, 0, 1, 0, 0.5, 0, 0, 1, 0, 0, 0, 0, 1]
    seed("object_annotations", "problems.json", json.dumps([
        {"reference": "a", "scans": [{"reference": "b", "rigid": [
            {"instance_reference": 1, "instance_rescan": 1, "symmetry": 7,
             "transform": row_major},
            {"instance_reference": "x", "instance_rescan": 1, "transform": [1, 2]}]}]},
        {"reference": "a", "scans": [{"reference": "b"}]}]))


def predictions():
    rescan = "0cac75ce-8d6f-2d13-8cf1-add4e795b9b0"
    seed("object_predictions", "text.txt",
         "# rescan_id instance_id qw qx qy qz tx ty tz\n"
         "%s 12 0.9238795 0 0 0.3826834 0.41 -0.12 0.00\n"
         "# rescan_id instance_id m0 ... m15 (column-major)\n"
         "%s 13 1 0 0 0 0 1 0 0 0 0 1 0 0.25 0.5 0 1\n" % (rescan, rescan))
    seed("object_predictions", "json.json", json.dumps({"scans": [{"rescan": rescan, "instances": [
        {"instance": 12, "quaternion": [0.9238795, 0, 0, 0.3826834],
         "translation": [0.41, -0.12, 0]},
        {"instance": 13, "transform": matrix(0.25, 0.5)},
        {"instance": 14, "transform": None}]}]}))
    seed("object_predictions", "problems.txt",
         "\ufeff%s 12 1 0 0 0 0 0\r\n"
         "%s -1 1 0 0 0 0 0 0\r\n"
         "%s 12 1.01 0 0 0 0 0 0\r\n"
         "%s 12 0.1 0 0 0 0 0 0\r\n"
         "%s 13 1 0 0 0 0 1 0 0 0 0 1 0 0.25 0.5 0 2\r\n"
         "%s 14 nan 0 0 0 0 0 0\r\n"
         "%s 15 1 0 0 0 0 0 0" % ((rescan,) * 7))
    seed("object_predictions", "json_problems.json",
         '{"scans": [{"rescan": 5, "instances": [{"instance": "x"}, {"instance": 1, '
         '"quaternion": [1, 0, 0], "translation": [0, 0, 0]}, {"instance": 2, "transform": '
         '[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2]}]}, {"instances": []}]}')
    # nlohmann::json throws json::out_of_range (not a parse_error) on a number that overflows.
    fixed("object_predictions", "number_overflow_1e400.json",
          '{"scans": [{"rescan": "r", "instances": [{"instance": 1, "transform": '
          '[1e400, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}]}]}')


def json_files():
    seed("json_file", "object.json", '{"scans": [{"scan": "seq01_01", "objects": []}]}')
    seed("json_file", "array.json", '[1, -2.5e3, "x\\u00e9", true, null, {"a": [{}]}]')
    seed("json_file", "syntax_error.json", '{"scans": [}')
    fixed("json_file", "number_overflow_1e400.json", '{"scans": [{"scan": 1e400}]}')


def depth_stores(store_dir):
    val = read(os.path.join(store_dir, "val.store"))
    seed("depth_store", "val_lz4.store", val)
    seed("depth_store", "train_zstd.store", read(os.path.join(store_dir, "train_zstd.store")))
    seed("depth_store", "truncated.store", val[:100])
    seed("depth_store", "header_only.store", val[:64])
    # Frame count 2^60 + n: frame_count * 48 wraps to the true index size n * 48, so the header
    # checks pass and the index vector is resized to 2^60 + n entries.
    wrapped = bytearray(val)
    count = struct.unpack_from("<Q", wrapped, 16)[0]
    struct.pack_into("<Q", wrapped, 16, (1 << 60) + count)
    fixed("depth_store", "frame_count_wraps.store", bytes(wrapped))


def images(synth):
    seq = os.path.join(synth, "seq01", "seq01_01")
    seed("images", "depth.png", read(os.path.join(seq, "frame-000000.rendered.depth.png")))
    seed("images", "color.jpg", read(os.path.join(seq, "frame-000000.color.jpg")))
    seed("images", "instances.png",
         read(os.path.join(synth, "semantics", "seq01_01", "frame-000001.instances.png")))
    seed("images", "gray8.png", png(4, 3, 8, 0, [bytes([0, 10, 20, 30])] * 3))
    seed("images", "rgb8.png", png(2, 2, 8, 2, [bytes([255, 0, 0, 0, 255, 0])] * 2))
    seed("images", "gray16.png", png(3, 2, 16, 0, [struct.pack(">HHH", 0, 1000, 65535)] * 2))
    seed("images", "truncated_depth.png",
         read(os.path.join(seq, "frame-000001.rendered.depth.png"))[:300])
    # DICOM files (128-byte preamble, "DICM", file meta group, a 16-bit image header and 8
    # bytes of pixel data) that imdecode hands to GDCM: 32767 x 32767 pixels are allocated in
    # full (2 GB, then bad_alloc or the OOM killer); 65535 x 65535 make OpenCV throw cv::Exception.
    for rows, name in ((0x7FFF, "dicom_2gb.depth.png"), (0xFFFF, "dicom_too_many_pixels.depth.png")):
        fixed("images", name, dicom(rows, rows))


def image_decodes():
    """Seeds of metrics/base/image_decode.h: every PNG kind and JPEG form it handles."""
    t = "image_decode"
    seed(t, "grey1.png", png(9, 2, 1, 0, [b"\xa5\x80"] * 2))
    seed(t, "grey4.png", png(3, 2, 4, 0, [b"\x1f\xa0"] * 2))
    seed(t, "grey16_trns.png", png(2, 2, 16, 0, [struct.pack(">HH", 1, 65535)] * 2,
                                   png_chunk(b"tRNS", b"\x00\x01")))
    palette = png_chunk(b"PLTE", bytes(range(12))) + png_chunk(b"tRNS", b"\x00\x80")
    seed(t, "palette2_trns.png", png(5, 2, 2, 3, [b"\x1b\xc0"] * 2, palette))
    seed(t, "grey_alpha16.png", png(2, 1, 16, 4, [struct.pack(">HHHH", 1, 2, 3, 4)]))
    seed(t, "rgba8.png", png(2, 1, 8, 6, [bytes(range(8))]))
    seed(t, "adam7_1x1.png", png(1, 1, 8, 2, [b"\x10\x20\x30"], interlace=1))
    exif6 = b"II*\x00\x08\x00\x00\x00\x01\x00\x12\x01\x03\x00\x01\x00\x00\x00\x06\x00\x00\x00\x00\x00\x00\x00"
    seed(t, "exif6.png", png(2, 1, 8, 2, [bytes(range(6))], png_chunk(b"eXIf", exif6)))
    baseline = turbojpeg(17, 9, 2, 90, 0)  # TJSAMP_420
    seed(t, "baseline420.jpg", baseline)
    seed(t, "progressive444.jpg", turbojpeg(17, 9, 0, 75, 16384))  # TJFLAG_PROGRESSIVE
    seed(t, "grey.jpg", turbojpeg(8, 8, 3, 90, 0))  # TJSAMP_GRAY
    app1 = b"Exif\x00\x00" + exif6
    seed(t, "exif6.jpg", baseline[:2] + b"\xff\xe1" + struct.pack(">H", len(app1) + 2) + app1 +
         baseline[2:])
    seed(t, "truncated.jpg", baseline[:len(baseline) * 2 // 3])


def dicom_element(group, elem, vr, value):
    if vr in (b"OB", b"OW", b"SQ", b"UN", b"UT"):
        return (struct.pack("<HH", group, elem) + vr + b"\x00\x00" + struct.pack("<I", len(value)) +
                value)
    return struct.pack("<HH", group, elem) + vr + struct.pack("<H", len(value)) + value


def dicom(rows, cols):
    el = dicom_element
    meta = (el(2, 1, b"OB", b"\x00\x01") + el(2, 2, b"UI", b"1.2.840.10008.5.1.4.1.1.7\x00") +
            el(2, 3, b"UI", b"1.2.3\x00") + el(2, 0x10, b"UI", b"1.2.840.10008.1.2.1\x00"))
    meta = el(2, 0, b"UL", struct.pack("<I", len(meta))) + meta
    body = (el(0x28, 2, b"US", struct.pack("<H", 1)) + el(0x28, 4, b"CS", b"MONOCHROME2 ") +
            el(0x28, 0x10, b"US", struct.pack("<H", rows)) +
            el(0x28, 0x11, b"US", struct.pack("<H", cols)) +
            el(0x28, 0x100, b"US", struct.pack("<H", 16)) +
            el(0x28, 0x101, b"US", struct.pack("<H", 16)) +
            el(0x28, 0x102, b"US", struct.pack("<H", 15)) +
            el(0x28, 0x103, b"US", struct.pack("<H", 0)) + el(0x7FE0, 0x10, b"OW", b"\x00" * 8))
    return b"\x00" * 128 + b"DICM" + meta + body


def obj_meshes():
    obj = ("# cube\nmtllib mesh.refined.mtl\nusemtl material_0\n"
           "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 1 1 0\n"
           "v 0 0 1 1 0 1\nv 1 0 1 0 1 1\nv 1 1 1 1 1 1\nv 0 1 1 0 0 0\n"
           "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
           "f 1/1 2/2 3/3 4/4\nf 5/1 8/4 7/3 6/2\nf 1/1 5/2 6/3 2/4\nf 2/1 6/2 7/3 3/4\n"
           "f 3/1 7/2 8/3 4/4\nf 5/1 1/2 4/3 8/4\n")
    mtl = "newmtl material_0\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd mesh.refined_0.png\n"
    texture = png(2, 2, 8, 2, [bytes([255, 0, 0, 0, 255, 0]), bytes([0, 0, 255, 255, 255, 255])])
    sep = b"\x00"
    seed("obj_mesh", "textured.obj", obj.encode() + sep + mtl.encode() + sep + texture)
    plain = ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nf 1 2 3\nf 1 -3 4\nf 2//1 3//1 4//1\n")
    seed("obj_mesh", "plain.obj", plain)
    seed("obj_mesh", "problems.obj",
         "mtllib mesh.refined.mtl\nv 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\nf 1/1 2 3\nf 1\n" +
         "\x00" + mtl + "\x00")


def ply_header(fmt, vertices, faces, labels=True):
    props = ["property float x", "property float y", "property float z",
             "property uchar red", "property uchar green", "property uchar blue"]
    if labels:
        props += ["property ushort objectId", "property ushort globalId", "property uchar NYU40"]
    return ("ply\nformat %s 1.0\ncomment fuzz seed\nelement vertex %d\n%s\n"
            "element face %d\nproperty list uchar int vertex_indices\nend_header\n"
            % (fmt, vertices, "\n".join(props), faces))


def ply_meshes():
    verts = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    ascii_body = "".join("%g %g %g 200 100 50 %d %d 3\n" % (x, y, z, i + 1, 7)
                         for i, (x, y, z) in enumerate(verts))
    ascii_body += "3 0 1 2\n4 0 2 3 1\n"
    seed("ply_mesh", "ascii.ply", ply_header("ascii", 4, 2) + ascii_body)
    binary = b"".join(struct.pack("<fffBBBHHB", x, y, z, 200, 100, 50, i + 1, 7, 3)
                      for i, (x, y, z) in enumerate(verts))
    binary += struct.pack("<Biii", 3, 0, 1, 2) + struct.pack("<Biiii", 4, 0, 2, 3, 1)
    seed("ply_mesh", "binary.ply", ply_header("binary_little_endian", 4, 2).encode() + binary)
    seed("ply_mesh", "no_labels.ply",
         ply_header("ascii", 3, 1, labels=False) + "0 0 0 1 2 3\n1 0 0 4 5 6\n0 1 0 7 8 9\n"
         "3 0 1 2\n")
    seed("ply_mesh", "truncated.ply",
         ply_header("binary_little_endian", 4, 2).encode() + binary[:-7])
    seed("ply_mesh", "bad_index.ply", ply_header("ascii", 4, 1) + ascii_body.split("3 0")[0] +
         "3 0 1 7\n")
    # An ASCII face index of 4.29e9 (cast from double to int) and a NaN colour (cast to uint8).
    fixed("ply_mesh", "face_index_4e9.ply", ply_header("ascii", 4, 1) +
          ascii_body.split("3 0")[0] + "3 0 1 4294967295\n")
    fixed("ply_mesh", "nan_colour.ply", ply_header("ascii", 4, 1) +
          ascii_body.split("3 0")[0].replace("200 100 50", "nan 100 50", 1) + "3 0 1 2\n")


def http(method, target, headers=(), body=b"", version="HTTP/1.1", length=True):
    """One request; a Content-Length is added for a body unless `length` is False."""
    if isinstance(body, str):
        body = body.encode("utf-8")
    head = "%s %s %s\r\n" % (method, target, version) + "Host: rio10\r\n"
    head += "".join("%s: %s\r\n" % h for h in headers)
    if length and (body or method in ("POST", "PATCH")):
        head += "Content-Length: %d\r\n" % len(body)
    return head.encode("utf-8") + b"\r\n" + body


def multipart(boundary, parts):
    """A multipart/form-data body from (name, filename or None, bytes) parts."""
    out = b""
    for name, filename, data in parts:
        if isinstance(data, str):
            data = data.encode("utf-8")
        disposition = 'form-data; name="%s"' % name
        if filename is not None:
            disposition += '; filename="%s"' % filename
        out += ("--%s\r\nContent-Disposition: %s\r\n" % (boundary, disposition)).encode()
        if filename is not None:
            out += b"Content-Type: text/plain\r\n"
        out += b"\r\n" + data + b"\r\n"
    return out + ("--%s--\r\n" % boundary).encode()


def chunked(data, size):
    out = b""
    for i in range(0, len(data), size):
        piece = data[i:i + size]
        out += b"%x\r\n" % len(piece) + piece + b"\r\n"
    return out + b"0\r\n\r\n"


def server_requests():
    """Connections for server_request_fuzz.cc: the fixture of tests/fuzz/memory_server.h (the
    dataset of tests/testing/test_world.h, users ann and ben, submissions 1 to 3)."""
    def poses(seq, x):
        return "".join("%s/frame-%06d 1 0 0 0 %.3f 0.25 1\n" % (seq, i, x + 0.5 * i)
                       for i in range(4))
    val = poses("seq01_02", 0.02)
    ann = ("Authorization", "Bearer @ANN_TOKEN@")
    ben = ("Authorization", "Bearer @BEN_TOKEN@")
    session = ("Cookie", "theme=dark; rio10_session=@SESSION@")
    csrf = ("X-CSRF-Token", "@CSRF@")
    anon_csrf = "ab" * 32
    name = "server_request"
    seed(name, "board.http",
         http("GET", "/api/v1/leaderboard?split=val&sort=e_f_0.05", [("Accept-Encoding", "gzip")]) +
         http("GET", "/api/v1/leaderboard") +
         http("GET", "/api/v1/leaderboard?split=tset&sort=nope&sort=e_f_0.05"))
    boundary = "rio10-boundary-7"
    form = multipart(boundary, [
        ("split", None, "val"), ("method", None, "fuzz method"),
        ("description", None, "d\u00e9j\u00e0 vu"), ("public", None, "yes"),
        ("paper_url", None, "https://example.org/paper"), ("code_url", None, ""),
        ("file", "poses.txt", val)])
    seed(name, "upload_multipart.http",
         http("POST", "/api/v1/submissions",
              [ann, ("Content-Type", "multipart/form-data; boundary=" + boundary),
               ("Expect", "100-continue")], form))
    seed(name, "upload_duplicate_field_cookie.http",
         http("POST", "/api/v1/submissions",
              [session, ("Content-Type", "multipart/form-data; boundary=" + boundary)],
              multipart(boundary, [("split", None, "val"), ("split", None, "test"),
                                   ("csrf_token", None, "x"), ("file", "p.txt", val)])))
    seed(name, "upload_chunked_query.http",
         http("POST", "/api/v1/submissions?split=test&method=m%20x&public=0&file_name=p.txt.gz",
              [ben, ("Transfer-Encoding", "chunked"), ("Content-Type", "text/plain")],
              chunked(gzip.compress(poses("seq01_03", 1.0).encode(), mtime=0), 40),
              length=False))
    seed(name, "upload_content_encoding_gzip.http",
         http("POST", "/api/v1/submissions?split=val&method=gz",
              [ann, ("Content-Encoding", "gzip"), ("Content-Type", "text/plain")],
              gzip.compress(gzip.compress(val.encode(), mtime=0), mtime=0)))
    seed(name, "session_patch_delete.http",
         http("GET", "/api/v1/session", [session]) +
         http("GET", "/api/v1/submissions", [session]) +
         http("PATCH", "/api/v1/submissions/1", [session, csrf,
              ("Content-Type", "application/json")],
              '{"method": "ann-val", "public": true, "paper_url": "http://a.b/c"}') +
         http("DELETE", "/api/v1/submissions/999", [session, csrf]))
    seed(name, "login_form.http",
         http("GET", "/api/v1/session") +
         http("POST", "/api/v1/login",
              [("Cookie", "rio10_csrf=" + anon_csrf),
               ("Content-Type", "application/x-www-form-urlencoded")],
              "name=ann&password=wrong+horse&csrf_token=" + anon_csrf))
    seed(name, "login_json.http",
         http("POST", "/api/v1/login",
              [("Cookie", "rio10_csrf=" + anon_csrf), ("Content-Type", "application/json")],
              json.dumps({"name": "ann", "password": "correct horse",
                          "csrf_token": anon_csrf})) +
         http("POST", "/api/v1/logout", [session, csrf, ("Content-Length", "0")]))
    seed(name, "submissions_errors.http",
         http("GET", "/api/v1/submissions/1/errors?format=txt") +
         http("GET", "/api/v1/submissions/1") +
         http("GET", "/api/v1/submissions/3/errors", [ben]) +
         http("GET", "/api/v1/submissions/2/errors", [ann]))
    seed(name, "pages.http",
         http("GET", "/", [("Accept-Encoding", "gzip, br")]) +
         http("GET", "/method/1") +
         http("GET", "/static/app.js", [("Accept-Encoding", "gzip")]) +
         http("HEAD", "/static/app.css", [("Range", "bytes=0-3,5-")]))
    seed(name, "health_metrics.http",
         http("GET", "/healthz", [("Connection", "Keep-Alive")], version="HTTP/1.0") +
         http("GET", "/metrics") +
         http("OPTIONS", "*") +
         http("GET", "/nope%zz?a=%ff&&=b", [("Connection", "close")]))
    seed(name, "bad_auth_framing.http",
         http("GET", "/api/v1/submissions", [("Authorization", "Basic YW5uOng=")]) +
         http("GET", "/api/v1/submissions", [("Authorization", "Bearer rio10_00")]) +
         http("POST", "/api/v1/login", [("Content-Length", "5"),
              ("Transfer-Encoding", "chunked")], b"0\r\n\r\n", length=False) +
         http("POST", "/api/v1/logout", [session], length=False))
    # A JSON login whose name is a number: value() threw type_error, a 500 (fixed: a 400).
    fixed(name, "login_json_name_number.http",
          http("POST", "/api/v1/login",
               [("Cookie", "rio10_csrf=" + anon_csrf), ("Content-Type", "application/json")],
               json.dumps({"name": 1, "password": "x", "csrf_token": anon_csrf})))


def main():
    if sys.argv[1:] == ["--server-requests"]:
        server_requests()  # needs no synthetic world
        return
    if sys.argv[1:] == ["--image-decode"]:
        image_decodes()  # needs no synthetic world
        return
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    synth, store_dir = sys.argv[1], sys.argv[2]
    pose_files(synth)
    uploads(synth)
    errors_files()
    stats_tables()
    intrinsics(synth)
    pose_matrices(synth)
    scene_graphs()
    annotations(synth)
    predictions()
    json_files()
    depth_stores(store_dir)
    images(synth)
    image_decodes()
    obj_meshes()
    ply_meshes()
    server_requests()


if __name__ == "__main__":
    main()
