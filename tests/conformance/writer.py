#!/usr/bin/python3
"""An independent writer of sequences in the format of datasets/FORMAT.md.

It was written from the shared FORMAT.md alone, by someone who had not read
mkpose's readers or its generator (src/mkpose/synth/), and shares no code with
either: what it writes is what another program following that page to the
letter would write. tests/e2e/conformance_test.cc has mkpose read its
sequences, in the variations the page allows (quoting, key order, line ends,
packed depth, RGB colour, device clock wraps, equal host times, dropped
frames, Nexus column layouts, foreground-only PCDs of several field types).

Scene: 4 Kinects at the corners of a workcell, looking at a person made of
capsules in a T-pose standing at the origin, facing +x (left = +y). The person
is absent for the first `--appear` seconds (so a background model can be
learnt), then stands still. Floor z = 0 and four walls at |x| = 3.5, |y| = 3.5.
The Vicon's markers lie on the body's front surface, half a segment width off
the bone, and the Vicon frame is turned 90 degrees about z from the world.

Usage: writer.py OUT [options]   (see --help)
"""
import argparse
import math
import os
import struct

import numpy as np

W, H = 640, 480          # depth (IR) image size, --depth-size
CW, CH = 640, 480        # colour image size, --color-size
T0 = 1418212800.0
DEV_HZ = 60e6
CONST_SHIFT, PIX, REF, DCMOS = 200, 0.1042, 120.0, 7.5
JOINTS = ["Head", "Neck", "Torso", "Pelvis", "LShoulder", "LElbow", "LWrist", "LHand",
          "RShoulder", "RElbow", "RWrist", "RHand", "LHip", "LKnee", "LAnkle", "LFoot",
          "RHip", "RKnee", "RAnkle", "RFoot"]

# ---------------------------------------------------------------- geometry
def rotz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def roty(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def world_from_cam_lookat(C, T):
    z = (T - C) / np.linalg.norm(T - C)
    x = np.cross(z, [0, 0, 1.0]); x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=1)  # columns = camera axes in world


def place(p, offset, yaw):
    """Person-local point (facing +x at the origin) to world: turn by yaw about z, then shift."""
    return rotz(yaw) @ np.asarray(p, float) + np.asarray(offset, float)


# person: capsules (a, b, radius, segment)
def person_capsules(offset=(0, 0, 0), yaw=0.0, label_base=0):
    caps = []
    def cap(a, b, r, s):
        caps.append((np.array(a, float), np.array(b, float), r, s))
    cap((0, 0, 1.58), (0, 0, 1.58), 0.11, 1)               # head
    cap((0, 0, 1.42), (0, 0, 1.50), 0.05, 2)               # neck
    for y in (0.07, -0.07):
        cap((0, y, 1.08), (0, y, 1.38), 0.12, 2)           # torso
    cap((0, -0.1, 0.93), (0, 0.1, 0.93), 0.12, 3)          # pelvis
    for sg, base in ((1, 4), (-1, 7)):
        cap((0, sg * 0.22, 1.40), (0, sg * 0.50, 1.40), 0.05, base)          # upper arm
        cap((0, sg * 0.50, 1.40), (0.02, sg * 0.75, 1.40), 0.04, base + 1)   # forearm
        cap((0.02, sg * 0.75, 1.40), (0.05, sg * 0.85, 1.40), 0.035, base + 2)  # hand
    for sg, base in ((1, 10), (-1, 13)):
        cap((0, sg * 0.10, 0.86), (0, sg * 0.11, 0.48), 0.075, base)         # thigh
        cap((0, sg * 0.11, 0.48), (0, sg * 0.12, 0.09), 0.055, base + 1)     # shank
        cap((0, sg * 0.12, 0.05), (0.17, sg * 0.12, 0.04), 0.035, base + 2)  # foot
    return [(place(a, offset, yaw), place(b, offset, yaw), r, label_base + s) for a, b, r, s in caps]


def spheres_of(caps):
    c, r, s = [], [], []
    for a, b, rad, seg in caps:
        L = np.linalg.norm(b - a)
        n = max(1, int(math.ceil(L / (0.35 * rad)))) + 1
        for t in np.linspace(0, 1, n):
            c.append(a + t * (b - a)); r.append(rad); s.append(seg)
    return np.array(c), np.array(r), np.array(s)


def joint_centres(offset=(0, 0, 0), yaw=0.0):
    j = {"Head": (0, 0, 1.58), "Neck": (0, 0, 1.46), "Torso": (0, 0, 1.22),
         "Pelvis": (0, 0, 0.95)}
    for sg, p in ((1, "L"), (-1, "R")):
        j[p + "Shoulder"] = (0, sg * 0.22, 1.40)
        j[p + "Elbow"] = (0, sg * 0.50, 1.40)
        j[p + "Wrist"] = (0.02, sg * 0.75, 1.40)
        j[p + "Hand"] = (0.04, sg * 0.82, 1.40)
        j[p + "Hip"] = (0, sg * 0.10, 0.86)
        j[p + "Knee"] = (0, sg * 0.11, 0.48)
        j[p + "Ankle"] = (0, sg * 0.12, 0.08)
        j[p + "Foot"] = (0.15, sg * 0.12, 0.04)
    return {k: place(v, offset, yaw) for k, v in j.items()}


def joint_surface(offset=(0, 0, 0), yaw=0.0):
    # Vicon markers on the front (+x) surface: half a segment width off the bone.
    rad = {"Head": 0.11, "Neck": 0.05, "Torso": 0.12, "Pelvis": 0.12, "Shoulder": 0.05,
           "Elbow": 0.05, "Wrist": 0.04, "Hand": 0.035, "Hip": 0.075, "Knee": 0.06,
           "Ankle": 0.055, "Foot": 0.035}
    out = {}
    for k, p in joint_centres().items():
        r = rad[k] if k in rad else rad[k[1:]]
        out[k] = place(p + np.array([r, 0, 0]), offset, yaw)
    return out


# ---------------------------------------------------------------- cameras
def undistort(xd, yd, d):
    k1, k2, p1, p2, k3 = d
    x, y = xd.copy(), yd.copy()
    for _ in range(30):
        r2 = x * x + y * y
        rad = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 ** 3
        dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        x = (xd - dx) / rad
        y = (yd - dy) / rad
    return x, y


def scale_K(K, w, h):
    """A 640x480 intrinsic matrix for another image size: the same field of view
    across the width (pixel centres at integers); extra rows (1280x1024: 5:4) are
    split evenly above and below, as the Kinect's high-resolution mode does."""
    s = w / 640.0
    K = K.copy()
    K[0, 0] *= s; K[1, 1] *= s
    K[0, 2] = (K[0, 2] + 0.5) * s - 0.5
    K[1, 2] = (K[1, 2] + 0.5) * s - 0.5 + (h - 480 * s) / 2.0
    return K


def make_kinects(n=4):
    ks = []
    target = np.array([0, 0, 0.85])
    for k in range(n):
        a = math.radians(45 + 90 * k)
        C = np.array([3.0 * math.cos(a), 3.0 * math.sin(a), 2.2])
        Rw_ir = world_from_cam_lookat(C, target)
        ir_K = np.array([[580.0 + k, 0, 314.5], [0, 579.0 + k, 235.5], [0, 0, 1]])
        rgb_K = np.array([[525.0, 0, 319.5], [0, 524.0, 239.5], [0, 0, 1]])
        ir_dist = np.array([-0.04, 0.08, 0.0005, -0.0003, 0.0])
        rgb_dist = np.array([0.05, -0.1, 0.0004, 0.0002, 0.0])
        R_rgb_ir = roty(math.radians(0.4)) @ rotz(math.radians(-0.3))
        t_rgb_ir = np.array([-0.025, 0.0002, 0.0003])
        # rgb_from_world = rgb_from_ir * ir_from_world
        R_ir_w = Rw_ir.T
        t_ir_w = -R_ir_w @ C
        R_rgb_w = R_rgb_ir @ R_ir_w
        t_rgb_w = R_rgb_ir @ t_ir_w + t_rgb_ir
        ir_K, rgb_K = scale_K(ir_K, W, H), scale_K(rgb_K, CW, CH)
        ks.append(dict(C=C, Rw_ir=Rw_ir, ir_K=ir_K, rgb_K=rgb_K, ir_dist=ir_dist,
                       rgb_dist=rgb_dist, R_rgb_ir=R_rgb_ir, t_rgb_ir=t_rgb_ir,
                       R_rgb_w=R_rgb_w, t_rgb_w=t_rgb_w,
                       serial="A00%09d%dA" % (3638135 + 77 * k, k)))
    return ks


def rays(K, dist, R_w_cam, w=None, h=None):
    w, h = w or W, h or H
    u, v = np.meshgrid(np.arange(w, dtype=float), np.arange(h, dtype=float))
    xd = (u - K[0, 2]) / K[0, 0]
    yd = (v - K[1, 2]) / K[1, 1]
    x, y = undistort(xd, yd, dist)
    d_cam = np.stack([x, y, np.ones_like(x)], axis=-1).reshape(-1, 3)
    return d_cam @ R_w_cam.T  # world direction with camera-z component 1


def cast(C, D, spheres):
    """Returns (t, segment, surface id) per ray; t is the camera-z depth."""
    n = D.shape[0]
    best = np.full(n, np.inf)
    seg = np.zeros(n, np.int32)
    surf = np.zeros(n, np.int32)  # 0 none, 1 floor, 2.. walls, 10 person
    # floor
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(D[:, 2] < 0, -C[2] / D[:, 2], np.inf)
        best = np.minimum(best, t); surf[best == t] = 1
        for i, (ax, w) in enumerate(((0, 3.5), (0, -3.5), (1, 3.5), (1, -3.5))):
            t = (w - C[ax]) / D[:, ax]
            t = np.where(t > 0, t, np.inf)
            m = t < best
            best[m] = t[m]; surf[m] = 2 + i
    for person in (spheres or []):
        cen, rad, sg, bc = person
        a = np.einsum("ij,ij->i", D, D)
        # bounding sphere prefilter
        br = 1.05
        oc = C - bc
        b0 = D @ oc
        disc0 = b0 * b0 - a * (oc @ oc - br * br)
        idx = np.nonzero(disc0 > 0)[0]
        Dd = D[idx]; aa = a[idx]
        tb = np.full(idx.size, np.inf); sb = np.zeros(idx.size, np.int32)
        for c, r, s in zip(cen, rad, sg):
            oc = C - c
            b = Dd @ oc
            disc = b * b - aa * (oc @ oc - r * r)
            ok = disc > 0
            t = np.where(ok, (-b - np.sqrt(np.where(ok, disc, 0))) / aa, np.inf)
            m = (t > 0) & (t < tb)
            tb[m] = t[m]; sb[m] = s
        m = tb < best[idx]
        best[idx[m]] = tb[m]; seg[idx[m]] = sb[m]; surf[idx[m]] = 10
    return best, seg, surf


SEG_COLOURS = np.array([[0, 0, 0], [230, 190, 160], [40, 80, 200], [30, 30, 120],
                        [200, 40, 40], [220, 70, 70], [240, 200, 170],
                        [40, 160, 40], [70, 200, 70], [240, 200, 170],
                        [120, 60, 20], [150, 90, 40], [20, 20, 20],
                        [120, 120, 20], [150, 150, 50], [20, 20, 20]], np.uint8)


def shade(C, D, t, seg, surf, w, h):
    P = C + D * np.where(np.isfinite(t), t, 0)[:, None]
    col = np.zeros((D.shape[0], 3), np.uint8)
    chk = ((np.floor(P[:, 0] / 0.5) + np.floor(P[:, 1] / 0.5)) % 2).astype(int)
    col[surf == 1] = np.where(chk[surf == 1, None] == 0, [90, 90, 90], [160, 160, 150])
    walls = [[180, 170, 140], [140, 170, 180], [170, 140, 180], [150, 180, 140]]
    for i in range(4):
        col[surf == 2 + i] = walls[i]
    m = surf == 10
    col[m] = SEG_COLOURS[seg[m] % 16]
    return col.reshape(h, w, 3)


def render_all(persons, n_kinects=4):
    ks = make_kinects(n_kinects)
    sph = []
    for i, (off, yaw) in enumerate(persons):
        c, r, s = spheres_of(person_capsules(off, yaw, 16 * i))
        sph.append((c, r, s, np.array([off[0], off[1], 0.85])))
    out = {}
    for k, c in enumerate(ks):
        D = rays(c["ir_K"], c["ir_dist"], c["Rw_ir"])
        for pres in (0, 1):
            t, seg, surf = cast(c["C"], D, sph if pres else None)
            out["depth%d_%d" % (k, pres)] = t.reshape(H, W).astype(np.float64)
            out["label%d_%d" % (k, pres)] = seg.reshape(H, W).astype(np.uint8)
        Rw_rgb = c["R_rgb_w"].T
        C_rgb = -Rw_rgb @ c["t_rgb_w"]
        Dr = rays(c["rgb_K"], c["rgb_dist"], Rw_rgb, CW, CH)
        for pres in (0, 1):
            t, seg, surf = cast(C_rgb, Dr, sph if pres else None)
            out["rgb%d_%d" % (k, pres)] = shade(C_rgb, Dr, t, seg, surf, CW, CH)
        out["irrays%d" % k] = D.reshape(H, W, 3)
    return out


# ---------------------------------------------------------------- encodings
def mm_from_raw(raw):
    fixed = (raw - 4.0 * CONST_SHIFT) / 4.0 - 0.375
    metric = fixed * PIX
    return 10.0 * (metric * REF / (DCMOS - metric) + REF)


def raw_from_m(z):
    z = np.asarray(z, float)
    valid = np.isfinite(z) & (z >= 0.4) & (z <= 8.0)
    zc = np.where(valid, z, 2.0) * 100.0
    a = zc - REF
    metric = a * DCMOS / (REF + a)
    raw = 4.0 * (metric / PIX + 0.375) + 4.0 * CONST_SHIFT
    r0 = np.round(raw)
    best = r0.copy(); err = np.full(z.shape, np.inf)
    for d in (-2, -1, 0, 1, 2):
        r = r0 + d
        zz = mm_from_raw(r) / 1000.0
        ok = (r >= 0) & (r < 2047) & (zz >= 0.4) & (zz <= 8.0)
        e = np.where(ok, np.abs(zz - np.where(valid, z, 2.0)), np.inf)
        m = e < err
        best[m] = r[m]; err[m] = e[m]
    out = np.where(valid & np.isfinite(err), best, 2047).astype(np.uint16)
    return out


def pack11(raw):
    v = raw.reshape(-1).astype(np.uint64) & 0x7ff
    g = v.reshape(-1, 8)
    bits = ((g[:, :, None] >> np.arange(10, -1, -1, dtype=np.uint64)) & 1).astype(np.uint8)
    bits = bits.reshape(-1)
    return np.packbits(bits).tobytes()


def depth_bytes(raw, enc):
    if enc == "raw11_pgm":
        return b"P5 %d %d 65535\n" % (W, H) + raw.astype("<u2").tobytes()
    return pack11(raw)


def bayer_bytes(rgb):
    b = np.empty((CH, CW), np.uint8)
    b[0::2, 0::2] = rgb[0::2, 0::2, 1]  # G
    b[0::2, 1::2] = rgb[0::2, 1::2, 0]  # R
    b[1::2, 0::2] = rgb[1::2, 0::2, 2]  # B
    b[1::2, 1::2] = rgb[1::2, 1::2, 1]  # G
    return b"P5 %d %d 255\n" % (CW, CH) + b.tobytes()


def ppm_bytes(rgb):
    return b"P6 %d %d 255\n" % (CW, CH) + rgb.astype(np.uint8).tobytes()


# ---------------------------------------------------------------- YAML
def yreal(v):
    v = float(v)
    if v == int(v) and abs(v) < 1e15:
        return "%d." % int(v)
    return "%.16e" % v


def ymat(m, order=None):
    m = np.atleast_2d(np.asarray(m, float))
    vals = [yreal(x) for x in m.reshape(-1)]
    lines, cur = [], ""
    for i, s in enumerate(vals):
        piece = s + (", " if i + 1 < len(vals) else "")
        if len(cur) + len(piece) > 60 and cur:
            lines.append(cur.rstrip()); cur = ""
        cur += piece
    lines.append(cur)
    data = "[ " + "\n       ".join(lines) + " ]"
    parts = {"rows": "   rows: %d" % m.shape[0], "cols": "   cols: %d" % m.shape[1],
             "dt": "   dt: d", "data": "   data: " + data}
    keys = order or ["rows", "cols", "dt", "data"]
    return "!!opencv-matrix\n" + "\n".join(parts[k] for k in keys)


SQUOTE = False
BLOCK = False
def ystr(s, quoted):
    if SQUOTE:
        return "'%s'" % s
    return '"%s"' % s if quoted else s


def ylist(vals):
    if BLOCK:
        return "\n" + "\n".join("   - %s" % v for v in vals)
    return "[ " + ", ".join(vals) + " ]"


def write_yaml(path, items, shuffle=False, nl="\n"):
    if shuffle:
        items = items[::-1]
        items = items[1::2] + items[0::2]
    text = "%YAML:1.0\n---\n" + "".join("%s: %s\n" % (k, v) for k, v in items)
    with open(path, "w", newline="") as f:
        f.write(text.replace("\n", nl))


# ---------------------------------------------------------------- PCD
def pcd_bytes(xyz, rgb, view, view_type="U1", compressed=False, padded=False):
    n = xyz.shape[0]
    vt = {"U1": ("U", 1, np.uint8), "F4": ("F", 4, np.float32), "U4": ("U", 4, np.uint32),
          "I4": ("I", 4, np.int32), "U2": ("U", 2, np.uint16)}[view_type]
    rgbf = rgb.astype(np.uint32)  # 0x00RRGGBB bits, stored as PCL's float rgb
    names = ["x", "y", "z", "rgb", "view"]
    types = ["F", "F", "F", "F", vt[0]]
    sizes = [4, 4, 4, 4, vt[1]]
    counts = [1, 1, 1, 1, 1]
    cols = [xyz[:, 0].astype("<f4"), xyz[:, 1].astype("<f4"), xyz[:, 2].astype("<f4"),
            rgbf.astype("<u4"), np.asarray(view).astype(np.dtype(vt[2]).newbyteorder("<"))]
    if padded:  # PCLPointCloud2 of a PointXYZRGB-like struct: "_" padding fields
        names.insert(3, "_"); types.insert(3, "U"); sizes.insert(3, 1); counts.insert(3, 4)
        cols.insert(3, np.zeros((n, 4), np.uint8))
        names.append("_"); types.append("U"); sizes.append(1); counts.append(3)
        cols.append(np.zeros((n, 3), np.uint8))
    hdr = ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
           "FIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\nWIDTH %d\nHEIGHT 1\n"
           "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n") % (
        " ".join(names), " ".join(map(str, sizes)), " ".join(types),
        " ".join(map(str, counts)), n, n, "binary_compressed" if compressed else "binary")
    if n == 0:
        return hdr.encode() + (struct.pack("<II", 0, 0) if compressed else b"")
    if not compressed:
        rec = [c.reshape(n, -1).view(np.uint8).reshape(n, -1) for c in cols]
        body = np.concatenate(rec, axis=1).tobytes()
        return hdr.encode() + body
    # field-major, then LZF with literal runs only (valid LZF)
    raw = b"".join(c.reshape(n, -1).view(np.uint8).reshape(n, -1).tobytes() for c in cols)
    out = bytearray()
    for i in range(0, len(raw), 32):
        chunk = raw[i:i + 32]
        out.append(len(chunk) - 1); out += chunk
    return hdr.encode() + struct.pack("<II", len(out), len(raw)) + bytes(out)


# ---------------------------------------------------------------- main
def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--depth", default="raw11_pgm", choices=["raw11_pgm", "raw11_packed"])
    ap.add_argument("--color", default="bayer_grbg", choices=["bayer_grbg", "rgb24"])
    ap.add_argument("--quoted", action="store_true", help="quote YAML strings")
    ap.add_argument("--shuffle", action="store_true", help="YAML keys in another order")
    ap.add_argument("--squote", action="store_true", help="single-quoted YAML strings")
    ap.add_argument("--block-lists", action="store_true", help="lists as OpenCV block lists")
    ap.add_argument("--other-subject", action="store_true", help="CSV also has another subject")
    ap.add_argument("--omit-joint", default=None, help="no column for this joint")
    ap.add_argument("--fg-empty", action="store_true", help="empty PCDs before the person appears")
    ap.add_argument("--gaps", action="store_true", help="kinect2 drops some depth and colour frames")
    ap.add_argument("--crlf", action="store_true", help="skeleton.csv with \\r\\n")
    ap.add_argument("--yaml-crlf", action="store_true", help="YAML files with \\r\\n")
    ap.add_argument("--blank-tail", type=int, default=0, help="trailing blank CSV lines")
    ap.add_argument("--decimals", type=int, default=4)
    ap.add_argument("--names-short", action="store_true", help="names row w/o trailing cells")
    ap.add_argument("--shuffle-cols", action="store_true", help="CSV joints in another order + markers")
    ap.add_argument("--drop", type=float, default=0.0, help="fraction of joint cells left empty")
    ap.add_argument("--vicon-span", default="full", choices=["full", "partial"])
    ap.add_argument("--accel", action="store_true", help="a-*.dump files in INDEX.txt")
    ap.add_argument("--extra-folder", action="store_true")
    ap.add_argument("--equal-times", action="store_true")
    ap.add_argument("--eq", default="kinects,colour,depth", help="which equal-time cases")
    ap.add_argument("--wrap", action="store_true", help="device clocks wrap 2^32")
    ap.add_argument("--invalid-cols", action="store_true", help="rightmost 8 columns 2047")
    ap.add_argument("--truth", action="store_true")
    ap.add_argument("--foreground", default=None, help="foreground-only; view type U1/F4/U4/I4/U2")
    ap.add_argument("--pcd-compressed", action="store_true")
    ap.add_argument("--pcd-padded", action="store_true")
    ap.add_argument("--seconds", type=float, default=2.6)
    ap.add_argument("--appear", type=float, default=1.2)
    ap.add_argument("--vicon-identity", action="store_true")
    ap.add_argument("--persons", type=int, default=1, choices=[1, 2],
                    help="2: a second person, --spacing m from the first along y, turned --yaw2")
    ap.add_argument("--spacing", type=float, default=1.5)
    ap.add_argument("--yaw2", type=float, default=90.0, help="second person's heading, degrees")
    ap.add_argument("--subjects", default=None,
                    help="comma-separated subject names, one per person (default Worker1[,Worker2])")
    ap.add_argument("--csv-subject-order", default=None,
                    help="comma-separated person indices: order of the subjects' columns in the CSVs")
    ap.add_argument("--kinects", type=int, default=4, choices=[1, 2, 3, 4])
    ap.add_argument("--depth-size", default="640x480", help="WxH of depth and label images")
    ap.add_argument("--color-size", default="640x480", help="WxH of colour images")
    a = ap.parse_args()

    global SQUOTE, BLOCK, W, H, CW, CH
    SQUOTE, BLOCK = a.squote, a.block_lists
    W, H = map(int, a.depth_size.split("x"))
    CW, CH = map(int, a.color_size.split("x"))
    NK = a.kinects
    if a.persons == 1:
        persons = [((0.0, 0.0, 0.0), 0.0)]
    else:  # both about the origin, a.spacing apart along y
        persons = [((0.0, -a.spacing / 2, 0.0), 0.0),
                   ((0.0, a.spacing / 2, 0.0), math.radians(a.yaw2))]
    subjects = (a.subjects.split(",") if a.subjects else
                ["Worker1", "Worker2"][:a.persons])
    assert len(subjects) == a.persons
    csv_order = ([int(x) for x in a.csv_subject_order.split(",")] if a.csv_subject_order
                 else list(range(a.persons)))
    assert sorted(csv_order) == list(range(a.persons))
    R = render_all(persons, NK)
    ks = make_kinects(NK)
    out = a.out
    os.makedirs(out, exist_ok=False)
    nl = "\r\n" if a.crlf else "\n"
    ynl = "\r\n" if a.yaml_crlf else "\n"
    q = a.quoted
    n_frames = int(round(a.seconds * 30))
    rng = np.random.default_rng(7)

    # ---- timing
    phases = [0.0, 0.0071, 0.0153, 0.0224]
    eq = a.eq.split(",") if a.equal_times else []
    if "kinects" in eq:
        phases[3] = phases[2]  # kinect2 and kinect3 share host times
    streams = []
    nominal = []  # exposure times that drive the device clock (dev_ts)
    for k in range(NK):
        dt = np.round(T0 + phases[k] + np.arange(n_frames) / 30.0 +
                      rng.uniform(-0.0005, 0.0005, n_frames), 6)
        ct = np.round(dt + 0.0117 + rng.uniform(-0.0005, 0.0005, n_frames), 6)
        if "kinects" in eq and k == 3:
            dt = streams[2][0].copy()
        if "colour" in eq and k == 0:
            ct[::3] = dt[::3]            # colour and depth at the same host time
        if "depth" in eq and k == 1:
            dt[41] = dt[40]              # two depth frames at the same host time
        streams.append((dt, ct))
        nominal.append((T0 + phases[k] + np.arange(n_frames) / 30.0,
                        T0 + phases[k] + 0.0117 + np.arange(n_frames) / 30.0))
    t_appear = T0 + a.appear

    # ---- sequence.yml
    name = os.path.basename(os.path.normpath(out))
    items = [("name", ystr(name, q)), ("kinects", "%d" % NK),
             ("subjects", ylist([ystr(sname, q) for sname in subjects])),
             ("depth_encoding", ystr(a.depth, q)), ("color_encoding", ystr(a.color, q)),
             ("depth_size", ylist([str(W), str(H)])), ("color_size", ylist([str(CW), str(CH)])),
             ("synthetic", "1" if a.truth else "0")]
    write_yaml(os.path.join(out, "sequence.yml"), items, a.shuffle, ynl)

    # ---- calibration
    os.makedirs(os.path.join(out, "calibration"))
    morder = ["dt", "data", "cols", "rows"] if a.shuffle else None
    for k, c in enumerate(ks):
        items = [("serial", ystr(c["serial"], q)),
                 ("rgb_K", ymat(c["rgb_K"], morder)), ("rgb_dist", ymat(c["rgb_dist"][None], morder)),
                 ("ir_K", ymat(c["ir_K"], morder)), ("ir_dist", ymat(c["ir_dist"][None], morder)),
                 ("rgb_from_ir_R", ymat(c["R_rgb_ir"], morder)),
                 ("rgb_from_ir_t", ymat(c["t_rgb_ir"][:, None], morder)),
                 ("rgb_from_world_R", ymat(c["R_rgb_w"], morder)),
                 ("rgb_from_world_t", ymat(c["t_rgb_w"][:, None], morder)),
                 ("depth_const_shift", "%d" % CONST_SHIFT), ("depth_ref_pix_size", yreal(PIX)),
                 ("depth_ref_dist", yreal(REF)), ("depth_dcmos_emitter", yreal(DCMOS)),
                 ("rms_rgb_intrinsics", yreal(0.21)), ("rms_ir_intrinsics", yreal(0.18)),
                 ("rms_rgb_ir_extrinsics", yreal(0.3)), ("rms_world", yreal(0.45))]
        if a.foreground is None:
            write_yaml(os.path.join(out, "calibration", "kinect%d.yml" % k), items, a.shuffle, ynl)
    if a.vicon_identity:
        Rv, tv = np.eye(3), np.zeros(3)
    else:
        Rv, tv = rotz(math.radians(90)), np.array([0.5, -0.3, 0.02])
    vicon_first = t_appear if a.vicon_span == "full" else t_appear + 0.2
    vicon_last = streams[0][0][-1] + 0.1 if a.vicon_span == "full" else T0 + a.seconds - 0.6
    items = [("world_from_vicon_R", ymat(Rv, morder)), ("world_from_vicon_t", ymat(tv[:, None], morder)),
             ("rate_hz", yreal(100.0)), ("first_frame_host_time", "%.6f" % vicon_first)]
    write_yaml(os.path.join(out, "calibration", "vicon.yml"), items, a.shuffle, ynl)

    # ---- vicon csv
    def write_csv(path, joints_per_person, drop):
        # joints_per_person[i]: world joints of person i (subject subjects[i])
        order = list(JOINTS)
        if a.shuffle_cols:
            order = order[::-1]
        cols = []  # names
        for pi in csv_order:
            for j in order:
                if j != a.omit_joint:
                    cols.append(subjects[pi] + ":" + j)
        if a.other_subject:
            cols = ["Visitor:" + j for j in order[:6]] + cols + ["Visitor:" + j for j in order[6:]]
        if a.shuffle_cols:
            cols.insert(3, subjects[csv_order[0]] + ":LASI")
            cols.insert(7, subjects[csv_order[0]] + ":RASI")
        by_name = {sname: i for i, sname in enumerate(subjects)}
        names = ",," + ",".join(c + ",," for c in cols)
        if a.names_short:
            names = names[:-2]
        axes = "Frame,Sub Frame" + ",X,Y,Z" * len(cols)
        units = ",," + ",".join(["mm,mm,mm"] * len(cols))
        lines = ["Trajectories", "100", names, axes, units]
        nfr = int(math.floor((vicon_last - vicon_first) * 100)) + 1
        fmt = "%%.%df" % a.decimals
        for f in range(1, nfr + 1):
            t = vicon_first + (f - 1) / 100.0
            cells = [str(f), "0"]
            for cname in cols:
                sname, j = cname.split(":")
                if cname.startswith("Visitor:"):
                    pv = Rv.T @ (joints_per_person[0][j] + np.array([9.0, 9.0, 0]) - tv) * 1000.0
                    cells += [fmt % x for x in pv]
                    continue
                joints_world = joints_per_person[by_name[sname]]
                present = t >= t_appear and j in joints_world
                if present and drop > 0 and rng.random() < drop:
                    present = False
                if not present:
                    cells += ["", "", ""]
                    continue
                pv = Rv.T @ (joints_world[j] - tv) * 1000.0
                cells += [fmt % x for x in pv]
            lines.append(",".join(cells))
        text = nl.join(lines) + nl + nl * a.blank_tail
        with open(path, "w", newline="") as fh:
            fh.write(text)

    os.makedirs(os.path.join(out, "vicon"))
    surfs = []
    for off, yaw in persons:
        surf = joint_surface(off, yaw)
        surf["LASI"] = place([0.12, 0.1, 0.98], off, yaw); surf["RASI"] = place([0.12, -0.1, 0.98], off, yaw)
        surfs.append(surf)
    write_csv(os.path.join(out, "vicon", "skeleton.csv"), surfs, a.drop)

    # ---- per-view images (encoded once; static scene)
    enc = {}
    for k in range(NK):
        for pres in (0, 1):
            raw = raw_from_m(R["depth%d_%d" % (k, pres)])
            if a.invalid_cols:
                raw[:, W - 8:] = 2047
            enc[("d", k, pres)] = depth_bytes(raw, a.depth)
            enc[("raw", k, pres)] = raw
            rgb = R["rgb%d_%d" % (k, pres)]
            enc[("c", k, pres)] = bayer_bytes(rgb) if a.color == "bayer_grbg" else ppm_bytes(rgb)
            lab = R["label%d_%d" % (k, pres)]
            enc[("l", k, pres)] = b"P5 %d %d 255\n" % (W, H) + lab.astype(np.uint8).tobytes()

    # ---- foreground-only
    if a.foreground:
        os.makedirs(os.path.join(out, "foreground"))
        clouds = []
        for k, c in enumerate(ks):
            raw = enc[("raw", k, 1)]
            lab = R["label%d_1" % k]
            z = mm_from_raw(raw.astype(float)) / 1000.0
            m = (lab > 0) & (raw < 2047) & (z >= 0.4) & (z <= 8)
            D = R["irrays%d" % k]
            P = c["C"] + D[m] * z[m][:, None]
            rgb = R["rgb%d_1" % k][m]  # approximate colour: same pixel of the rgb image
            rgbu = (rgb[:, 0].astype(np.uint32) << 16) | (rgb[:, 1].astype(np.uint32) << 8) | rgb[:, 2]
            clouds.append((P, rgbu, np.full(P.shape[0], k)))
        xyz = np.concatenate([c[0] for c in clouds]); rgbu = np.concatenate([c[1] for c in clouds])
        view = np.concatenate([c[2] for c in clouds])
        body = pcd_bytes(xyz, rgbu, view, a.foreground, a.pcd_compressed, a.pcd_padded)
        for i in range(n_frames):
            ts = [streams[k][0][i] for k in range(NK)]
            t = sum(ts) / NK
            if t < t_appear:
                if a.fg_empty:
                    with open(os.path.join(out, "foreground", "f-%f.pcd" % t), "wb") as fh:
                        fh.write(pcd_bytes(np.zeros((0, 3)), np.zeros(0, np.uint32), np.zeros(0), a.foreground))
                continue
            with open(os.path.join(out, "foreground", "f-%f.pcd" % t), "wb") as fh:
                fh.write(body)
        return

    # ---- recordings
    offsets = [123456789, 987654321, 3000000000, 42]
    if a.wrap:
        offsets = [2 ** 32 - int(DEV_HZ * (0.9 + 0.2 * k)) for k in range(4)]
    for k in range(NK):
        kd = os.path.join(out, "kinect%d" % k)
        os.makedirs(kd)
        dt, ct = streams[k]
        entries = []
        def dev(t):
            return (offsets[k] + int(round((t - T0) * DEV_HZ))) % 2 ** 32
        cext = "pgm" if a.color == "bayer_grbg" else "ppm"
        ckind = "b" if a.color == "bayer_grbg" else "r"
        dext = "pgm" if a.depth == "raw11_pgm" else "raw"
        for i in range(n_frames):
            if a.gaps and k == 2 and i in (20, 50, 51, 60):
                continue
            pres = 1 if dt[i] >= t_appear else 0
            fn = "d-%f-%d.%s" % (dt[i], dev(nominal[k][0][i]), dext)
            entries.append((dt[i], 0 if not (a.equal_times and i % 2) else 2, fn, enc[("d", k, pres)]))
            if a.truth:
                os.makedirs(os.path.join(out, "truth", "kinect%d" % k), exist_ok=True)
                with open(os.path.join(out, "truth", "kinect%d" % k,
                                       "l" + fn[1:fn.rfind(".")] + ".pgm"), "wb") as fh:
                    fh.write(enc[("l", k, pres)])
            cpres = 1 if ct[i] >= t_appear else 0
            if a.gaps and k in (1, 2) and i in (30, 45, 46):
                continue
            fn = "%s-%f-%d.%s" % (ckind, ct[i], dev(nominal[k][1][i]), cext)
            entries.append((ct[i], 1, fn, enc[("c", k, cpres)]))
            if a.accel:
                ta = round(dt[i] + 0.001, 6)
                entries.append((ta, 3, "a-%f-0.dump" % ta,
                                struct.pack("<hhhbbxxxxxxxxxxxx", 12, -819, 3, 0, 0)))
        entries.sort(key=lambda e: (e[0], e[1]))
        with open(os.path.join(kd, "INDEX.txt"), "w") as fh:
            for t, _, fn, data in entries:
                fh.write(fn + "\n")
                with open(os.path.join(kd, fn), "wb") as g:
                    g.write(data)
    if a.extra_folder:
        os.makedirs(os.path.join(out, "notes", "raw_vicon"))
        with open(os.path.join(out, "notes", "README.txt"), "w") as fh:
            fh.write("operator notes\n")
        with open(os.path.join(out, "kinect0", "thumbs.db"), "wb") as fh:
            fh.write(b"\0" * 10)
    if a.truth:
        write_csv(os.path.join(out, "truth", "joints.csv"),
                  [joint_centres(off, yaw) for off, yaw in persons], 0.0)


if __name__ == "__main__":
    main()
