#!/usr/bin/env python3
"""The malformed-input catalogue (issue 22): several hundred bad inputs for every input format
and command of `facet`, generated into a temporary folder from a few valid files that `facet`
writes itself, each run with a time limit and classified:

  refused   a clean refusal: non-zero exit, one message that names the file, key or option
  unclear   refused, but the message names neither the file nor the key, field or option
  accepted  a valid input (an awkward path) or a mutation that leaves the file valid, accepted
  wrong-accept   an input that must be refused, accepted (exit 0)
  wrong-reject   a valid input (an awkward path) refused
  crash     killed by a signal, a sanitizer report, 'terminate called', or a C++ exception
            type name (std::bad_alloc, basic_string, nlohmann, ...) in the message
  hang      past the time limit
  half-written   an output left behind by a refused command, or a temporary by any command

It prints one table per class and exits 1 on any crash, hang or half-written output (the
other classes are reported: `--strict` fails on them too). Inputs are small (a 'small' preset
RGL file, an 8 × 8 film) so that the default suite runs it in well under a minute.

Usage: malformed_inputs.py --facet PATH/TO/facet [--jobs N] [--keep DIR] [--strict] [-v]
"""
import argparse
import concurrent.futures as cf
import math
import os
import random
import re
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time

TIMEOUT_S = 20
CRASH_MARKS = [
    "AddressSanitizer", "UndefinedBehaviorSanitizer", "runtime error:", "LeakSanitizer",
    "terminate called", "std::", "bad_alloc", "basic_string", "vector::", "out_of_range",
    "invalid_argument", "nlohmann", "json.exception", "what():", "Segmentation fault",
    "core dumped", "Assertion", "stoi", "stod",
]
TEMP_NAME = re.compile(r"^\..*\.tmp\d+-\d+(\.[^.]*)?$")


class Case:
    """One run: argv (after `facet -q`), in folder cwd; expect 'refuse', 'accept' or 'any';
    names: strings of which the message must hold one (default: the input's file name);
    outs: the output paths (relative to cwd) a refusal must not leave behind."""

    def __init__(self, group, label, argv, cwd, expect="refuse", names=None, outs=(), stdin=b"", env=None):
        self.group, self.label, self.argv, self.cwd = group, label, argv, cwd
        self.expect, self.names, self.outs, self.stdin, self.env = expect, names, list(outs), stdin, env or {}
        self.result = None  # (class, detail)


# ---------------------------------------------------------------- the valid files, from facet


def facet_run(facet, args, cwd, check=True, stdin=b""):
    r = subprocess.run([facet, "-q"] + args, cwd=cwd, input=stdin, capture_output=True, timeout=300)
    if check and r.returncode != 0:
        sys.exit(f"catalogue: setting up, facet {' '.join(args)} failed: {r.stderr.decode(errors='replace')}")
    return r


def write(path, data):
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def read(path):
    with open(path, "rb") as f:
        return f.read()


# The RGL tensor file header: magic, version, count, then per field u16 name length, name,
# u16 ndim, u8 dtype, u64 offset, u64 shape[ndim] (brdf/rgl/tensor_file.h).
def tensor_fields(data):
    count = struct.unpack_from("<I", data, 14)[0]
    pos, fields = 18, []
    for _ in range(count):
        n = struct.unpack_from("<H", data, pos)[0]
        name_at = pos + 2
        name = data[name_at:name_at + n].decode(errors="replace")
        pos = name_at + n
        ndim = struct.unpack_from("<H", data, pos)[0]
        dtype = data[pos + 2]
        offset = struct.unpack_from("<Q", data, pos + 3)[0]
        shape_at = pos + 11
        shape = list(struct.unpack_from(f"<{ndim}Q", data, shape_at))
        fields.append(dict(name=name, name_at=name_at, ndim_at=pos, dtype_at=pos + 2, dtype=dtype,
                           offset_at=pos + 3, offset=offset, shape_at=shape_at, shape=shape))
        pos = shape_at + 8 * ndim
    return fields, pos


def patched(data, at, new):
    return data[:at] + new + data[at + len(new):]


# ------------------------------------------------------------------------------ the catalogue


def build_cases(facet, work, rng):
    cases = []
    good = os.path.join(work, "good")
    os.makedirs(good)
    # Valid inputs.
    facet_run(facet, ["measure", "--model", "ggx_conductor", "--preset", "small", "--rgb", "-o", "good.bsdf"], good)
    facet_run(facet, ["measure", "--model", "lambertian", "--preset", "small", "--isotropic", "-o", "spectral.bsdf"], good)
    facet_run(facet, ["fit", "good.bsdf", "-o", "good.fbrdf", "--preset", "tiny"], good)
    # A version 7 file (a residual table after the lobes), small.
    facet_run(facet, ["fit", "good.bsdf", "-o", "residual.fbrdf", "--preset", "tiny", "--residual", "6,4,5,4,2"], good)
    # A spectral pack (brdf/rgl/spectral_pack.h) of the spectral file.
    facet_run(facet, ["pack", "spectral.bsdf", "-o", "pack.bsdf", "--rank", "2"], good)
    # A corrected fit (compress/corrected_fit.h) of the RGB file, through its tiny fit.
    facet_run(facet, ["pack", "good.bsdf", "--fit", "good.fbrdf", "--correction", "4", "-o", "corrected.bsdf"], good)
    write(os.path.join(good, "mesh.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n")
    scene = ('{"camera": {"position": [0, 0.3, 3], "look_at": [0, 0, 0], "fov": 40},\n'
             ' "film": {"width": 8, "height": 8}, "integrator": {"spp": 1, "seed": 3},\n'
             ' "materials": {"m": {"type": "diffuse", "reflectance": [0.5, 0.5, 0.5]}, "g": {"type": "measured", "file": "good.bsdf"}},\n'
             ' "shapes": [{"type": "sphere", "radius": 0.8, "material": "g"}, {"type": "obj", "file": "mesh.obj", "material": "m"}],\n'
             ' "environment": {"type": "studio"}}\n')
    write(os.path.join(good, "scene.json"), scene)
    facet_run(facet, ["render", "scene.json", "--spp", "1", "-o", "r0"], good)
    facet_run(facet, ["render", "scene.json", "--spp", "1", "--first-sample", "1", "-o", "r1"], good)
    bsdf, spectral, fbrdf = read(os.path.join(good, "good.bsdf")), read(os.path.join(good, "spectral.bsdf")), read(os.path.join(good, "good.fbrdf"))
    exr = read(os.path.join(good, "r0.exr"))
    residual = read(os.path.join(good, "residual.fbrdf"))
    pack = read(os.path.join(good, "pack.bsdf"))
    corrected = read(os.path.join(good, "corrected.bsdf"))

    def case_dir(group):
        d = tempfile.mkdtemp(prefix=group + "-", dir=work)
        for f in ("r1.exr", "mesh.obj", "good.bsdf", "good.fbrdf"):
            os.link(os.path.join(good, f), os.path.join(d, f))
        return d

    pair = b"0 0 1 0.6 0 0.8\n0.6 0 0.8 0 -0.6 0.8\n"

    # ---- material files: facet info / eval / fit / export
    def material(group, label, name, data, expect="refuse", commands=("info", "eval"), names=None):
        d = case_dir(group)
        write(os.path.join(d, name), data)
        for c in commands:
            if c == "info":
                cases.append(Case(group, label, ["info", name], d, expect, names))
            elif c == "eval":
                cases.append(Case(group, label, ["eval", name], d, expect, names, stdin=pair))
            elif c == "fit":
                cases.append(Case(group, label, ["fit", name, "-o", "out.fbrdf", "--preset", "tiny"], d, expect, names, outs=["out.fbrdf"]))
            elif c == "pack":
                cases.append(Case(group, label, ["pack", name, "-o", "out.bsdf"], d, expect, names, outs=["out.bsdf"]))
            elif c == "unpack":
                cases.append(Case(group, label, ["pack", "--unpack", name, "-o", "out.bsdf"], d, expect, names,
                                  outs=["out.bsdf"]))
            elif c == "correct-file":  # the file to correct a fit of (the good RGB file's fit)
                cases.append(Case(group, label, ["pack", name, "--fit", "good.fbrdf", "-o", "out.bsdf"], d, expect, names,
                                  outs=["out.bsdf"]))
            elif c == "correct-fit":  # the fit to correct (of the good RGB file)
                cases.append(Case(group, label, ["pack", "good.bsdf", "--fit", name, "-o", "out.bsdf"], d, expect,
                                  names or [name], outs=["out.bsdf"]))
            elif c == "export":
                cases.append(Case(group, label, ["export", name, "-o", "out.binary"], d, expect, names, outs=["out.binary"]))
            elif c == "render":
                sc = scene.replace('"file": "good.bsdf"', '"file": "%s"' % name)
                write(os.path.join(d, "s.json"), sc)
                cases.append(Case(group, label, ["render", "s.json", "-o", "out"], d, expect, names or [name], outs=["out.exr", "out.png"]))

    # RGL .bsdf
    fields, header_end = tensor_fields(bsdf)
    offsets = sorted(set(list(range(0, min(header_end + 8, 400), 7)) + [header_end - 1, header_end, header_end + 1] +
                         [rng.randrange(header_end, len(bsdf)) for _ in range(12)] + [len(bsdf) - 1]))
    for i, at in enumerate(offsets):
        material("rgl-truncated", f"truncated at byte {at} of {len(bsdf)}", "t.bsdf", bsdf[:at],
                 commands=("info", "eval") if i % 4 == 0 else ("info",))
    for k in range(40):
        at = rng.randrange(0, header_end)
        b = bytes([rng.randrange(256)])
        material("rgl-corrupt-byte", f"header byte {at} set to {b[0]}", "c.bsdf", patched(bsdf, at, b), expect="any",
                 commands=("info", "eval"))
    for k in range(10):
        at = rng.randrange(header_end, len(bsdf))
        material("rgl-corrupt-byte", f"data byte {at} set to 0xff", "c.bsdf", patched(bsdf, at, b"\xff"), expect="any",
                 commands=("eval",))
    for f in fields:
        nm = f["name"]
        if f["dtype"] in (10, 11) and math.prod(f["shape"]) > 0:
            fmt = "<f" if f["dtype"] == 10 else "<d"
            nan = struct.pack(fmt, float("nan"))
            mid = f["offset"] + (math.prod(f["shape"]) // 2) * struct.calcsize(fmt)
            material("rgl-nan", f"NaN in the middle of field '{nm}'", "n.bsdf", patched(bsdf, mid, nan),
                     commands=("info", "eval", "fit"), names=["n.bsdf"])
            material("rgl-nan", f"NaN first in field '{nm}'", "n.bsdf", patched(bsdf, f["offset"], nan), commands=("eval",))
            inf = struct.pack(fmt, float("inf"))
            material("rgl-nan", f"+Inf first in field '{nm}'", "n.bsdf", patched(bsdf, f["offset"], inf), commands=("eval",))
            neg = struct.pack(fmt, -1.0)
            material("rgl-nan", f"-1 first in field '{nm}'", "n.bsdf", patched(bsdf, f["offset"], neg), expect="any",
                     commands=("eval",))
        for big in (2**31, 2**40, 2**63 + 5, 0):
            if not f["shape"]:
                continue
            # An empty description, or an empty 'valid' mask (kept, never read), is still a file.
            material("rgl-huge-dims", f"field '{nm}' dimension 0 = {big}", "h.bsdf",
                     patched(bsdf, f["shape_at"], struct.pack("<Q", big)), commands=("info", "eval"),
                     expect="any" if big == 0 and nm in ("description", "valid") else "refuse")
        material("rgl-huge-dims", f"field '{nm}' ndim 60000", "h.bsdf", patched(bsdf, f["ndim_at"], struct.pack("<H", 60000)))
        material("rgl-huge-dims", f"field '{nm}' offset past the end", "h.bsdf",
                 patched(bsdf, f["offset_at"], struct.pack("<Q", len(bsdf) + 8)))
        material("rgl-huge-dims", f"field '{nm}' dtype 77", "h.bsdf", patched(bsdf, f["dtype_at"], b"\x4d"))
        wrong = ("X" + nm[1:]) if nm else "X"
        material("rgl-field-name", f"field '{nm}' renamed '{wrong}'", "w.bsdf",
                 patched(bsdf, f["name_at"], wrong.encode()), expect="any", commands=("info", "eval"))
        raw = bytes([0xff, 0x1b, 0x07]) + nm.encode()[3:]
        material("rgl-field-name", f"field '{nm}' name of control bytes", "w.bsdf", patched(bsdf, f["name_at"], raw),
                 expect="any", commands=("info", "eval"))
    material("rgl-header", "field count 2^32-1", "f.bsdf", patched(bsdf, 14, struct.pack("<I", 0xFFFFFFFF)))
    material("rgl-header", "version 2.0", "f.bsdf", patched(bsdf, 12, b"\x02\x00"))
    material("rgl-header", "bad magic", "f.bsdf", b"tensor_fil\x00\x00" + bsdf[12:])
    material("rgl-header", "empty file", "f.bsdf", b"")
    material("rgl-header", "text posing as .bsdf", "f.bsdf", b"hello world, not a tensor\n" * 4)
    material("rgl-header", "spectral file truncated in its data", "s.bsdf", spectral[:len(spectral) * 2 // 3],
             commands=("info", "eval", "render"))
    material("rgl-header", "truncated file as a scene material", "t.bsdf", bsdf[:header_end + 40], commands=("render",))
    material("rgl-header", "truncated, fit", "t.bsdf", bsdf[:len(bsdf) // 2], commands=("fit", "export"))

    # MERL .binary: three int32 dimensions then 3 doubles a cell (90 × 90 × 180).
    cells = 90 * 90 * 180
    hdr = struct.pack("<3i", 90, 90, 180)
    for label, data in [("header only", hdr), ("header + 1 byte", hdr + b"\0"), ("11 bytes", hdr[:11]),
                        ("one double short", hdr + b"\0" * (24 * cells - 8)),
                        ("half the doubles", hdr + b"\0" * (12 * cells)),
                        ("trailing bytes", hdr + b"\0" * (24 * cells + 5)),
                        ("dims 0 0 0", struct.pack("<3i", 0, 0, 0) + b"\0" * 64),
                        ("dims negative", struct.pack("<3i", -90, 90, 180) + b"\0" * 64),
                        ("dims huge", struct.pack("<3i", 4096, 4096, 4096) + b"\0" * 64),
                        ("dims 2^31-1", struct.pack("<3i", 2**31 - 1, 2**31 - 1, 2**31 - 1)),
                        ("dims of another table, whole", struct.pack("<3i", 2, 2, 2) + b"\0" * (24 * 8))]:
        material("merl-size", label, "m.binary", data, commands=("info",))
    full = bytearray(hdr + struct.pack("<d", 0.1) * (3 * cells))
    struct.pack_into("<d", full, 12 + 8 * (cells + 77), float("nan"))
    material("merl-nan", "NaN in the green channel", "m.binary", bytes(full), commands=("info", "eval"))
    full = bytearray(hdr + struct.pack("<d", 0.1) * (3 * cells))
    struct.pack_into("<d", full, 12 + 8 * 1234, -5.0)
    # MERL marks a cell without data by a negative value: accepted, and counted by facet info.
    material("merl-negative", "-5 in the red channel (a no-data cell)", "m.binary", bytes(full), expect="any",
             commands=("info", "eval"))

    # .fbrdf
    for i, at in enumerate(sorted(set(list(range(0, 200, 9)) + [len(fbrdf) // 2, len(fbrdf) - 8, len(fbrdf) - 1]))):
        material("fbrdf-truncated", f"truncated at byte {at} of {len(fbrdf)}", "t.fbrdf", fbrdf[:at],
                 commands=("info", "eval") if i % 3 == 0 else ("info",))
    for k in range(8):
        at = rng.randrange(8, len(fbrdf) - 8)
        material("fbrdf-checksum", f"byte {at} flipped (checksum no longer matches)", "c.fbrdf",
                 patched(fbrdf, at, bytes([fbrdf[at] ^ 0x5a])), commands=("info", "eval"))
    material("fbrdf-checksum", "checksum zeroed", "c.fbrdf", fbrdf[:-8] + b"\0" * 8)
    for v in (0, 6, 99, 2**32 - 1):
        material("fbrdf-version", f"version {v}", "v.fbrdf", patched(fbrdf, 8, struct.pack("<I", v)))
    material("fbrdf-version", "bad magic", "v.fbrdf", b"FBRDX\0\0\0" + fbrdf[8:])
    material("fbrdf-version", "an RGL file named .fbrdf", "v.fbrdf", bsdf, expect="any")
    material("fbrdf-version", "truncated, as a scene material", "t.fbrdf", fbrdf[:100], commands=("render",))
    # Version 7: the residual section (rank, 4 axes, rows, coefficients), found by its first
    # axis (6 nodes, square root, [0, pi/2]); truncated inside it, and its fields made wrong with
    # the checksum made right again, so that the reader's own checks refuse them.
    head = struct.pack("<IIBBBBff", 2, 6, 1, 0, 0, 0, 0.0, math.pi / 2)
    sec = residual.find(head)
    assert sec > 0, "the residual section of residual.fbrdf was not found"
    material("fbrdf-residual", "version 7 as written", "r.fbrdf", residual, expect="accept")
    for at in sorted({sec, sec + 4, sec + 20, sec + 68, sec + 100, (sec + len(residual)) // 2, len(residual) - 20}):
        material("fbrdf-residual", f"truncated at byte {at} of {len(residual)} (residual at {sec})", "t.fbrdf",
                 residual[:at], commands=("info",))

    def with_checksum(data):
        h = 0xcbf29ce484222325
        for c in data[:-8]:
            h = ((h ^ c) * 0x100000001b3) & 0xffffffffffffffff
        return data[:-8] + struct.pack("<Q", h)

    for label, at, value in [("rank 0", sec, struct.pack("<I", 0)), ("rank 65", sec, struct.pack("<I", 65)),
                             ("rank 2^32-1", sec, struct.pack("<I", 2**32 - 1)),
                             ("theta_h' axis of 4096 nodes", sec + 4, struct.pack("<I", 4096)),
                             ("theta_h' axis of 0 nodes", sec + 4, struct.pack("<I", 0)),
                             ("theta_h' axis periodic", sec + 10, bytes([1])),
                             ("phi_d axis not periodic", sec + 4 + 48 + 6, bytes([0])),
                             ("theta_h' range NaN", sec + 12, struct.pack("<f", float("nan"))),
                             ("a basis row's f16 scale NaN", sec + 68, struct.pack("<f", float("nan"))),
                             ("a coefficient infinite", len(residual) - 12, struct.pack("<f", float("inf")))]:
        material("fbrdf-residual", label, "p.fbrdf", with_checksum(patched(residual, at, value)))

    # A spectral pack: as written, truncated, and fields made wrong one at a time.
    material("rgl-pack", "spectral pack as written", "p.bsdf", pack, expect="accept", commands=("info", "eval", "unpack"))
    pfields, pheader_end = tensor_fields(pack)
    for i, at in enumerate(sorted({10, pheader_end - 3, pheader_end + 5, len(pack) // 2, len(pack) - 1})):
        material("rgl-pack", f"truncated at byte {at} of {len(pack)}", "t.bsdf", pack[:at],
                 commands=("info", "unpack", "pack") if i % 2 == 0 else ("eval",))
    byname = {f["name"]: f for f in pfields}
    for nm, label, value in [("pack_basis", "NaN", struct.pack("<f", float("nan"))),
                             ("pack_scale", "-1", struct.pack("<f", -1.0)),
                             ("pack_scale", "+Inf", struct.pack("<f", float("inf"))),
                             ("pack_coeffs", "an f16 infinity", struct.pack("<H", 0x7c00)),
                             ("pack_coeffs", "an f16 NaN", struct.pack("<H", 0x7e00)),
                             ("ndf", "NaN", struct.pack("<f", float("nan"))),
                             ("sigma", "-1", struct.pack("<f", -1.0)),
                             ("pack_version", "version 2", struct.pack("<I", 2)),
                             ("vndf_size", "a side of 5000", struct.pack("<I", 5000)),
                             ("vndf_size", "a side of 1", struct.pack("<I", 1)),
                             ("wavelengths", "out of order", struct.pack("<f", 1e5))]:
        material("rgl-pack", f"field '{nm}': {label} first", "v.bsdf", patched(pack, byname[nm]["offset"], value),
                 commands=("info", "eval", "unpack"))
    for nm in ("pack_coeffs", "pack_basis", "vndf_size"):
        material("rgl-pack", f"field '{nm}' dimension 0 = 2^40", "h.bsdf",
                 patched(pack, byname[nm]["shape_at"], struct.pack("<Q", 2**40)), commands=("info", "eval"))
    material("rgl-pack", "an RGB file given to facet pack", "rgb.bsdf", bsdf, commands=("pack",))
    material("rgl-pack", "a plain .bsdf given to facet pack --unpack", "s.bsdf", spectral, commands=("unpack",))

    # A corrected fit: as written, truncated, fields made wrong one at a time; wrong inputs to make one.
    material("rgl-corrected", "corrected fit as written", "c.bsdf", corrected, expect="accept",
             commands=("info", "eval", "unpack"))
    cfields, cheader_end = tensor_fields(corrected)
    for i, at in enumerate(sorted({10, cheader_end - 3, cheader_end + 5, len(corrected) // 2, len(corrected) - 1})):
        material("rgl-corrected", f"truncated at byte {at} of {len(corrected)}", "t.bsdf", corrected[:at],
                 commands=("info", "unpack", "correct-file") if i % 2 == 0 else ("eval",))
    cbyname = {f["name"]: f for f in cfields}
    for nm, label, value in [("corrected_fit_version", "version 2", struct.pack("<I", 2)),
                             ("correction", "an f16 NaN", struct.pack("<H", 0x7e00)),
                             ("correction", "an f16 infinity", struct.pack("<H", 0x7c00)),
                             ("correction", "9 (beyond ln 100)", struct.pack("<H", 0x4880)),
                             ("ndf", "an f16 NaN", struct.pack("<H", 0x7e00)),
                             ("ndf", "-1", struct.pack("<H", 0xbc00)),
                             ("tables", "a side of 5000", struct.pack("<I", 5000)),
                             ("tables", "a side of 1", struct.pack("<I", 1)),
                             ("phi_i", "NaN", struct.pack("<f", float("nan"))),
                             ("theta_i", "-1", struct.pack("<f", -1.0)),
                             ("fit", "a bad magic", b"XBRDF")]:
        material("rgl-corrected", f"field '{nm}': {label} first", "v.bsdf", patched(corrected, cbyname[nm]["offset"], value),
                 commands=("info", "eval", "unpack"))
    for nm in ("correction", "ndf", "fit"):
        material("rgl-corrected", f"field '{nm}' dimension 0 = 2^40", "h.bsdf",
                 patched(corrected, cbyname[nm]["shape_at"], struct.pack("<Q", 2**40)), commands=("info", "eval"))
    material("rgl-corrected", "a corrected fit given as the file to correct", "c.bsdf", corrected, commands=("correct-file",))
    material("rgl-corrected", "a corrected fit given as the fit", "c.bsdf", corrected, commands=("correct-fit",))
    material("rgl-corrected", "a spectral pack given as the file to correct", "p.bsdf", pack, commands=("correct-file",))
    for at in (8, len(fbrdf) // 2, len(fbrdf) - 1):
        material("rgl-corrected", f"the fit truncated at byte {at} of {len(fbrdf)}", "f.fbrdf", fbrdf[:at],
                 commands=("correct-fit",))

    # ---- scene JSON: facet render (and run)
    def scene_case(group, label, text, names, expect="refuse", extra=None, command="render"):
        d = case_dir(group)
        write(os.path.join(d, "s.json"), text)
        for name, data in (extra or {}).items():
            write(os.path.join(d, name), data)
        if command == "render":
            cases.append(Case(group, label, ["render", "s.json", "-o", "out"], d, expect, names, outs=["out.exr", "out.png"]))
        else:
            cases.append(Case(group, label, ["run", "s.json", "-o", "run", "--preset", "tiny", "--spp", "1"], d, expect, names,
                              outs=["run"]))

    sub = lambda a, b: scene.replace(a, b, 1)
    for a, b, key in [('"film"', '"flim"', "flim"), ('"width"', '"widht"', "widht"), ('"fov"', '"fvo"', "fvo"),
                      ('"reflectance"', '"reflectence"', "reflectence"), ('"radius"', '"raduis"', "raduis"),
                      ('"spp": 1', '"spp": 1, "sppp": 2', "sppp"), ('"type": "studio"', '"type": "stuido"', "stuido"),
                      ('"type": "sphere"', '"type": "spehre"', "spehre"), ('"type": "diffuse"', '"type": "difuse"', "difuse"),
                      ('"material": "g"', '"material": "nope"', "nope"), ('"camera"', '"camera": {}, "camera2"', "camera2")]:
        scene_case("scene-wrong-key", f"{a} → {b}", sub(a, b), [key])
    for a, b, key in [('"width": 8', '"width": "8"', "film.width"), ('"width": 8', '"width": 8.5', "film.width"),
                      ('"width": 8', '"width": -8', "film.width"), ('"width": 8', '"width": 0', "film.width"),
                      ('"width": 8', '"width": null', "film.width"), ('"spp": 1', '"spp": [1]', "integrator.spp"),
                      ('"fov": 40', '"fov": 400', "camera.fov"), ('"fov": 40', '"fov": 1e400', "camera.fov"),
                      ('"radius": 0.8', '"radius": "big"', "radius"), ('"position": [0, 0.3, 3]', '"position": [0, 0.3]', "camera.position"),
                      ('"position": [0, 0.3, 3]', '"position": {"x": 0}', "camera.position"),
                      ('"reflectance": [0.5, 0.5, 0.5]', '"reflectance": [2, 0.5, 0.5]', "reflectance"),
                      ('"shapes": [', '"shapes": 5, "x": [', "shapes"), ('"seed": 3', '"seed": -3', "integrator.seed"),
                      ('"materials": {', '"materials": [], "y": {', "materials")]:
        scene_case("scene-wrong-type", f"{a} → {b}", sub(a, b), [key])
    scene_case("scene-missing-file", "mesh file missing", sub('"file": "mesh.obj"', '"file": "none.obj"'), ["none.obj"])
    scene_case("scene-missing-file", "material file missing", sub('"file": "good.bsdf"', '"file": "none.bsdf"'), ["none.bsdf"])
    scene_case("scene-missing-file", "material file missing (facet run)", sub('"file": "good.bsdf"', '"file": "none.bsdf"'),
               ["none.bsdf"], command="run")
    scene_case("scene-missing-file", "material file is a folder", sub('"file": "good.bsdf"', '"file": "."'), ["file"])
    scene_case("scene-missing-file", "material file is the scene", sub('"file": "good.bsdf"', '"file": "s.json"'), ["s.json"])
    scene_case("scene-missing-file", "mesh file is a folder", sub('"file": "mesh.obj"', '"file": "."'), ["file"])
    for w, h in [(16384, 16384), (16385, 8), (100000, 100000), (16384, 1)]:
        scene_case("scene-huge-film", f"film {w} × {h}", sub('"width": 8, "height": 8', f'"width": {w}, "height": {h}'),
                   ["width", "height", "film", "memory"], expect="refuse" if (w, h) != (16384, 1) else "any")
    scene_case("scene-huge-film", "spp 2^25", sub('"spp": 1', '"spp": 33554432'), ["spp"])
    scene_case("scene-huge-film", "max_depth 100000", sub('"spp": 1', '"spp": 1, "max_depth": 100000'), ["max_depth"])
    for label, text in [("empty file", ""), ("not JSON", "film: 8"), ("truncated JSON", scene[:len(scene) // 2]),
                        ("a JSON array", "[1, 2]"), ("duplicate key", sub('"film"', '"film": {}, "film"')),
                        ("NUL byte", scene[:30] + "\0" + scene[30:]), ("invalid UTF-8", scene[:30] + "\udcff" + scene[30:]),
                        ("deep nesting", "[" * 100000 + "]" * 100000), ("no shapes", sub('"shapes": [', '"x": [')),
                        ("lambda range inverted", sub('"height": 8', '"height": 8, "lambda_min": 800, "lambda_max": 400'))]:
        data = text.encode("utf-8", errors="surrogateescape")
        d = case_dir("scene-syntax")
        write(os.path.join(d, "s.json"), data)
        cases.append(Case("scene-syntax", label, ["render", "s.json", "-o", "out"], d, "refuse", ["s.json"], outs=["out.exr", "out.png"]))

    # ---- OBJ, through a scene
    obj_scene = sub('"file": "mesh.obj"', '"file": "x.obj"')
    for label, text in [("garbage", "this is not an obj\n\x01\x02"), ("binary junk", bytes(rng.randrange(256) for _ in range(300))),
                        ("empty", ""), ("face index 0", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
                        ("face index 4 of 3", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"),
                        ("face index 2^40", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 1099511627776\n"),
                        ("face index -5 of 3", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -5\n"),
                        ("face index 99999999999999999999", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n"),
                        ("nan vertex", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), ("inf vertex", "v inf 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
                        ("huge vertex", "v 1e30 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), ("1.5x vertex", "v 1.5x 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
                        ("zero normal", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\n"),
                        ("normal index 9", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//9 2//1 3//1\n"),
                        ("texture index 9", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/9 2/1 3/1\n"),
                        ("face of 2 vertices", "v 0 0 0\nv 1 0 0\nf 1 2\n"), ("a face and no vertices", "f 1 2 3\n"),
                        ("1000-gon of 3 vertices", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf " + " ".join(["1 2 3"] * 334) + "\n"),
                        ("mtllib missing", "mtllib none.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
                        ("long line", "v " + "1" * 200000 + " 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")]:
        expect = "any" if label in ("mtllib missing", "1000-gon of 3 vertices", "empty") else "refuse"
        scene_case("obj", label, obj_scene, ["x.obj"], expect=expect, extra={"x.obj": text if isinstance(text, bytes) else text.encode()})

    # ---- EXR: facet compare and facet merge
    def exr_case(group, label, data, expect="refuse", name="x.exr"):
        d = case_dir(group)
        write(os.path.join(d, name), data)
        # compare reads any image by its content (a PNG named .exr is an image); merge only renders.
        cases.append(Case(group, label, ["compare", name, "r1.exr", "-o", "heat.png", "--json", "stats.json"], d,
                          "any" if "PNG" in label else expect, [name],
                          outs=["heat.png", "stats.json"]))
        cases.append(Case(group, label, ["merge", name, "r1.exr", "-o", "m"], d, expect, [name], outs=["m.exr", "m.png"]))

    for i, at in enumerate(sorted(set([0, 3, 4, 8, 40, 100, 200, 300, 350] + [rng.randrange(300, len(exr)) for _ in range(10)] +
                                      [len(exr) // 2, len(exr) - 1]))):
        exr_case("exr-truncated", f"truncated at byte {at} of {len(exr)}", exr[:at])
    exr_case("exr-not-exr", "text named .exr", b"not an image\n")
    exr_case("exr-not-exr", "a .bsdf named .exr", bsdf)
    exr_case("exr-not-exr", "a PNG named .exr", read(os.path.join(good, "r0.png")))
    for k in range(6):
        at = rng.randrange(8, min(len(exr), 400))
        exr_case("exr-corrupt", f"header byte {at} xor 0x55", patched(exr, at, bytes([exr[at] ^ 0x55])), expect="any")
    oiiotool = shutil.which("oiiotool")
    if oiiotool:
        for label, args in [("one channel", ["--create", "8x8", "1"]), ("RGB, no variance layer", ["--create", "8x8", "3"]),
                            ("RGBA, 16 x 16", ["--create", "16x16", "4"])]:
            d = case_dir("exr-channels")
            subprocess.run([oiiotool] + args + ["-d", "float", "-o", "x.exr"], cwd=d, check=True, capture_output=True)
            cases.append(Case("exr-channels", label, ["merge", "x.exr", "r1.exr", "-o", "m"], d, "refuse", ["x.exr"], outs=["m.exr", "m.png"]))
            cases.append(Case("exr-channels", label, ["compare", "x.exr", "r1.exr", "-o", "heat.png"], d,
                              "refuse" if label != "RGB, no variance layer" and "16" in label or label == "one channel" else "any",
                              ["x.exr"], outs=["heat.png"]))
        d = case_dir("exr-channels")
        subprocess.run([oiiotool, "r1.exr", "--chnames", "R,G,B,variance.R,variance.Q,variance.B,variance.Y", "-o", "x.exr"],
                       cwd=d, check=False, capture_output=True)
        if os.path.exists(os.path.join(d, "x.exr")):
            cases.append(Case("exr-channels", "variance.G renamed", ["merge", "x.exr", "r1.exr", "-o", "m"], d, "refuse",
                              ["x.exr", "variance.G"], outs=["m.exr", "m.png"]))
    d = case_dir("exr-merge")
    cases.append(Case("exr-merge", "one part twice", ["merge", "r1.exr", "r1.exr", "-o", "m"], d, "refuse", ["r1.exr"], outs=["m.exr", "m.png"]))
    cases.append(Case("exr-merge", "-o an input", ["merge", "r1.exr", "-o", "r1"], d, "refuse", ["r1.exr", "-o"]))

    # ---- options
    d = case_dir("options")
    for label, argv, names in [
            ("eval --lambda outside", ["eval", "good.bsdf", "--lambda", "5000"], ["--lambda", "5000"]),
            ("fit --preset bogus", ["fit", "good.bsdf", "-o", "o.fbrdf", "--preset", "bogus"], ["--preset", "bogus"]),
            ("fit --target-error -1", ["fit", "good.bsdf", "-o", "o.fbrdf", "--target-error", "-1"], ["--target-error"]),
            ("render --spp 0", ["render", "s.json", "--spp", "0", "-o", "out"], ["--spp"]),
            ("render --spp x", ["render", "s.json", "--spp", "x", "-o", "out"], ["--spp"]),
            ("render --threads -2", ["render", "s.json", "--threads", "-2", "-o", "out"], ["--threads"]),
            ("measure --model nope", ["measure", "--model", "nope", "-o", "o.bsdf"], ["--model", "nope"]),
            ("measure --param bad", ["measure", "--model", "ggx_conductor", "--param", "alpha=x", "-o", "o.bsdf"], ["alpha"]),
            ("measure -o .txt", ["measure", "--model", "lambertian", "-o", "o.txt"], ["-o", "o.txt"]),
            ("export -o .txt", ["export", "good.bsdf", "-o", "o.txt"], ["-o", "o.txt"]),
            ("batch status of nothing", ["batch", "status", "noplan"], ["noplan"]),
            ("batch fit of nothing", ["batch", "fit", "nomats", "-o", "plan"], ["nomats"]),
            ("compare --mask missing", ["compare", "r1.exr", "r1.exr", "-o", "h.png", "--mask", "none.exr"], ["none.exr"]),
            ("unknown subcommand", ["frobnicate"], ["frobnicate"])]:
        write(os.path.join(d, "s.json"), scene)
        cases.append(Case("options", label, argv, d, "refuse", names, stdin=pair))

    # ---- awkward paths: valid inputs under awkward names (accepted), and the wrong kind of path
    for name in ["with space", "per%cent %x", "quote's \"dq\"", "ünïcødé ☃", "-leading dash", "semi;colon", "new\nline"]:
        d = case_dir("paths-valid")
        sub_dir = os.path.join(d, name)
        os.makedirs(sub_dir)
        shutil.copy(os.path.join(good, "good.bsdf"), os.path.join(sub_dir, name + ".bsdf"))
        shutil.copy(os.path.join(good, "mesh.obj"), os.path.join(sub_dir, name + ".obj"))
        write(os.path.join(sub_dir, name + ".json"),
              scene.replace('"good.bsdf"', '"%s.bsdf"' % name.replace('"', '\\"').replace("\n", "\\n"))
                   .replace('"mesh.obj"', '"%s.obj"' % name.replace('"', '\\"').replace("\n", "\\n")))
        p = os.path.join(".", name, name) if name.startswith("-") else os.path.join(name, name)
        cases.append(Case("paths-valid", f"info '{name}'", ["info", p + ".bsdf"], d, "accept"))
        cases.append(Case("paths-valid", f"eval '{name}'", ["eval", p + ".bsdf"], d, "accept", stdin=pair))
        cases.append(Case("paths-valid", f"render '{name}'", ["render", p + ".json", "-o", p + " out"], d, "accept"))
        cases.append(Case("paths-valid", f"merge into '{name}'", ["merge", "r1.exr", "-o", p + " merged"], d, "accept"))
    d = case_dir("paths-wrong")
    os.makedirs(os.path.join(d, "adir.bsdf"))
    os.makedirs(os.path.join(d, "out.exr"))
    os.makedirs(os.path.join(d, "o.fbrdf"))
    write(os.path.join(d, "s.json"), scene)
    for label, argv, names, outs in [
            ("info of a folder named .bsdf", ["info", "adir.bsdf"], ["adir.bsdf"], []),
            ("eval of a folder", ["eval", "adir.bsdf"], ["adir.bsdf"], []),
            ("info of a missing file", ["info", "missing.bsdf"], ["missing.bsdf"], []),
            ("render -o where OUT.exr is a folder", ["render", "s.json", "-o", "out"], ["out.exr"], ["out.png"]),
            ("fit -o a folder", ["fit", "good.bsdf", "-o", "o.fbrdf", "--preset", "tiny"], ["o.fbrdf"], []),
            ("render -o under /proc", ["render", "s.json", "-o", "/proc/facet/out"], ["/proc"], []),
            ("render -o under a file", ["render", "s.json", "-o", "good.bsdf/out"], ["good.bsdf"], []),
            ("fit -o unwritable /sys", ["fit", "good.bsdf", "-o", "/sys/o.fbrdf", "--preset", "tiny"], ["/sys"], []),
            ("measure -o /proc", ["measure", "--model", "lambertian", "--preset", "small", "-o", "/proc/o.bsdf"], ["/proc"], []),
            ("compare -o a folder", ["compare", "r1.exr", "r1.exr", "-o", "adir.bsdf"], ["adir.bsdf"], []),
            ("merge -o under /proc", ["merge", "r1.exr", "-o", "/proc/m"], ["/proc"], []),
            ("export -o a folder", ["export", "good.bsdf", "-o", "adir.bsdf"], ["adir.bsdf"], []),
            ("batch fit -o a file", ["batch", "fit", ".", "-o", "good.bsdf"], ["good.bsdf"], [])]:
        cases.append(Case("paths-wrong", label, argv, d, "refuse", names, outs=outs))
    return cases


# ------------------------------------------------------------------------------ running, classifying


def listing(d):
    out = set()
    for root, dirs, files in os.walk(d):
        for n in dirs + files:
            out.add(os.path.relpath(os.path.join(root, n), d))
    return out


def run_case(facet, c):
    before = listing(c.cwd)
    env = dict(os.environ, FACET_MEMORY_LIMIT="2G", **c.env)
    t0 = time.monotonic()
    try:
        p = subprocess.Popen([facet, "-q"] + c.argv, cwd=c.cwd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, env=env, start_new_session=True)
        out, err = p.communicate(c.stdin, timeout=TIMEOUT_S)
        rc = p.returncode
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        return ("hang", f"no exit in {TIMEOUT_S} s")
    secs = time.monotonic() - t0
    msg = err.decode(errors="replace").strip()
    text = msg + "\n" + out.decode(errors="replace")
    after = listing(c.cwd)
    new = sorted(after - before)
    temps = [n for n in new if TEMP_NAME.match(os.path.basename(n)) or ".pair-journal" in n]
    if rc < 0:
        return ("crash", f"signal {-rc}: {msg[-300:]}")
    for m in CRASH_MARKS:
        if m in text:
            return ("crash", f"'{m}' in: {msg[-300:]}")
    if temps:
        return ("half-written", f"left {temps}")
    if rc != 0:
        left = [o for o in c.outs if o in new]
        if left:
            return ("half-written", f"refused but left {left}: {msg[-200:]}")
        if c.expect == "accept":
            return ("wrong-reject", msg[-300:])
        names = c.names or [os.path.basename(a) for a in c.argv if os.path.exists(os.path.join(c.cwd, a)) or "." in a][:1]
        lines = [line for line in msg.splitlines() if line.strip()]
        if not any(n in msg for n in names):
            return ("unclear", f"names none of {names}: {msg[-300:]}")
        if len(lines) > 3:
            return ("unclear", f"{len(lines)} lines: {msg[-300:]}")
        return ("refused", msg.splitlines()[-1][:160] if msg else "")
    if c.expect == "refuse":
        return ("wrong-accept", f"exit 0 in {secs:.1f} s: {text.strip()[:200]}")
    return ("accepted", f"{secs:.2f} s")


CLASSES = ["crash", "hang", "half-written", "wrong-accept", "wrong-reject", "unclear", "refused", "accepted"]
FAILING = {"crash", "hang", "half-written"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--facet", required=True)
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--keep", help="generate into this folder and keep it")
    ap.add_argument("--strict", action="store_true", help="fail on wrong accepts, wrong rejects and unclear messages too")
    ap.add_argument("--only", help="run only the groups whose name contains this")
    ap.add_argument("-v", "--verbose", action="store_true", help="print every case")
    args = ap.parse_args()
    facet = os.path.abspath(args.facet)
    work = args.keep or tempfile.mkdtemp(prefix="facet-catalogue-")
    os.makedirs(work, exist_ok=True)
    t0 = time.monotonic()
    try:
        cases = build_cases(facet, work, random.Random(22))
        if args.only:
            cases = [c for c in cases if args.only in c.group]
        t1 = time.monotonic()
        # The cases of one folder run one after the other (what a case leaves there is judged
        # against what was there before it), the folders in parallel.
        folders = {}
        for c in cases:
            folders.setdefault(c.cwd, []).append(c)

        def run_folder(group):
            for c in group:
                t = time.monotonic()
                c.result = run_case(facet, c)
                c.secs = time.monotonic() - t

        with cf.ThreadPoolExecutor(args.jobs) as pool:
            list(pool.map(run_folder, folders.values()))
        by = {k: [c for c in cases if c.result[0] == k] for k in CLASSES}
        for k in CLASSES:
            shown = by[k] if (k not in ("refused", "accepted") or args.verbose) else []
            print(f"\n== {k}: {len(by[k])}")
            for c in shown:
                print(f"  [{c.group}] {c.label}: facet {' '.join(c.argv)}\n      {c.result[1]}")
        groups = sorted(set(c.group for c in cases))
        print("\n%-20s" % "group" + "".join("%14s" % k for k in CLASSES))
        for g in groups:
            print("%-20s" % g + "".join("%14d" % sum(1 for c in cases if c.group == g and c.result[0] == k) for k in CLASSES))
        print("%-20s" % "total" + "".join("%14d" % len(by[k]) for k in CLASSES))
        if args.verbose:
            for g in groups:
                print("%-20s %6.1f s" % (g, sum(c.secs for c in cases if c.group == g)))
        print(f"\n{len(cases)} cases in {time.monotonic() - t0:.1f} s (set-up {t1 - t0:.1f} s)")
        bad = [k for k in CLASSES if by[k] and (k in FAILING or (args.strict and k in ("wrong-accept", "wrong-reject", "unclear")))]
        if bad:
            print("FAILED: " + ", ".join(f"{len(by[k])} {k}" for k in bad))
            return 1
        return 0
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
