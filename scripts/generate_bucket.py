#!/usr/bin/env python3
"""Generates the excavator bucket meshes and the two excavator URDFs of soil_dem.

Usage (from the package root, Debian python3 + numpy only):
    /usr/bin/python3 scripts/generate_bucket.py            # writes urdf/ and prints capacities
    /usr/bin/python3 scripts/generate_bucket.py --check    # only prints, writes nothing

Writes
    urdf/excavator_plain.urdf, urdf/excavator_teeth.urdf      one arm, two bucket designs
    urdf/meshes/bucket_plain.stl, bucket_teeth.stl            collision meshes (binary STL)
    urdf/meshes/bucket_plain_visual.stl, bucket_teeth_visual.stl
                                                              visual meshes (the same surfaces,
                                                              double-sided so that viewers that
                                                              cull back faces show both sides)

Frames (documented in docs/bucket.md): the arm moves in the x-z plane of the base link (x forward,
z up); every revolute joint turns about -y, so a positive angle turns counter-clockwise when the
plane is seen with x to the right and z up. The bucket link origin is the bucket pivot (the pin
on the stick), its x axis points from the pivot to the middle of the cutting edge (the lip, at
x = TIP_RADIUS), y is across the width, and the shell lies on the +z side of the strike plane,
so the mouth opens towards -z.

The bucket surface is a zero-thickness shell, open at the mouth only: the wrapper (back and
bottom plate, one profile swept across the width) and two flat side plates that share the
wrapper's edge vertices. Its triangles are wound so that their normals point out of the cavity.
Closed by the strike plane (lip to back edge) it encloses the struck volume, which is computed
here by the divergence theorem on that closed surface and checked against the profile area
times the width. The heaped capacity adds the SAE J296 heap: material above the strike plane
with 1:1 slopes rising from all four edges of the opening.

The tests in test/engine/kinematics_test.cpp check the numbers printed here (triangle counts,
bounding box, joint origins), so change them together.
"""
import argparse
import math
import os
import struct
import sys

import numpy as np

# ---------------------------------------------------------------------------------------------
# Arm (mid-size, ~20 t class excavator). Lengths in m, angles in rad.
# ---------------------------------------------------------------------------------------------
BOOM_FOOT = (0.15, 0.0, 1.95)   # boom pivot in the base frame (base origin: ground, swing axis)
BOOM_LENGTH = 5.70              # boom pivot -> stick pivot
STICK_LENGTH = 2.90             # stick pivot -> bucket pivot
STICK_PITCH = 1.9               # URDF rpy pitch of stick_joint's origin (stick hangs 1.9 rad
                                # clockwise from the boom line at q = 0)
BUCKET_PITCH = 0.5              # URDF rpy pitch of bucket_joint's origin
# name: (lower, upper, effort N m, velocity rad/s)
JOINT_LIMITS = {
    "boom_joint": (-0.55, 1.05, 6.0e5, 0.6),
    "stick_joint": (-0.90, 0.75, 3.0e5, 0.8),
    "bucket_joint": (-1.70, 1.30, 1.5e5, 1.2),
}

# ---------------------------------------------------------------------------------------------
# Bucket (1 m wide, ~1 m3 heaped). The profile is drawn in strike coordinates (s, n): s along the
# strike line from the lip (s = 0) to the back edge (s = MOUTH_LENGTH), n the depth from the
# strike line into the shell. It is the polygon lip -> C1 -> C2 -> back edge with its two
# corners rounded.
# ---------------------------------------------------------------------------------------------
WIDTH = 1.00                    # inner width between the side plates
MOUTH_LENGTH = 1.30             # lip -> back edge along the strike plane
DEPTH = 0.80                    # depth of the back wall below the strike plane
C1 = (0.55, DEPTH)              # bottom plate / back wall corner
C2 = (MOUTH_LENGTH - 0.06, DEPTH)  # back wall / top plate corner
R1 = 0.45                       # fillet radius at C1 (wrapper)
R2 = 0.30                       # fillet radius at C2
TIP_RADIUS = 1.50               # pivot -> lip
PIVOT_ANGLE = math.radians(12.0)  # direction lip -> pivot, from the strike line towards the shell
SPACING = 0.05                  # target edge length along the profile and the strike line
WIDTH_DIVISIONS = 20            # wrapper strips across the width
SIDE_RINGS = 4                  # concentric rings of the side plate triangulation
BUCKET_MASS = 750.0             # kg (inertial only)

# Teeth ("Excavator buckets" n.d., Fig. 5; docs/references.md): wedges on the lip, continuing the
# bottom plate.
TEETH_Y = (-0.40, -0.20, 0.00, 0.20, 0.40)
TOOTH_LENGTH = 0.16             # protrusion beyond the lip
TOOTH_OVERLAP = 0.06            # how far the wedge reaches back over the bottom plate
TOOTH_BASE_WIDTH = 0.10
TOOTH_BASE_THICKNESS = 0.08
TOOTH_TIP_WIDTH = 0.06          # the tip is a chisel edge (zero thickness)


# ---------------------------------------------------------------------------------------------
# Profile
# ---------------------------------------------------------------------------------------------
def fillet(a, p, c, r):
    """Tangent points and centre of a radius-r fillet at corner p between a and c."""
    a, p, c = map(np.asarray, (a, p, c))
    u = (a - p) / np.linalg.norm(a - p)
    w = (c - p) / np.linalg.norm(c - p)
    half = 0.5 * math.acos(float(np.clip(u @ w, -1.0, 1.0)))
    d = r / math.tan(half)
    bis = (u + w) / np.linalg.norm(u + w)
    return p + u * d, p + w * d, p + bis * (r / math.sin(half))


def segment_points(a, b, spacing):
    n = max(1, int(math.ceil(np.linalg.norm(b - a) / spacing - 1e-9)))
    return [a + (b - a) * (k / n) for k in range(n)]  # excludes b


def arc_points(t0, t1, centre, r, spacing):
    a0 = math.atan2(t0[1] - centre[1], t0[0] - centre[0])
    a1 = math.atan2(t1[1] - centre[1], t1[0] - centre[0])
    da = (a1 - a0 + math.pi) % (2 * math.pi) - math.pi  # the short way round
    n = max(1, int(math.ceil(abs(da) * r / spacing - 1e-9)))
    return [centre + r * np.array([math.cos(a0 + da * k / n), math.sin(a0 + da * k / n)])
            for k in range(n)]  # excludes t1


def profile_sn():
    """Wrapper profile in strike coordinates, from the lip to the back edge (both included)."""
    lip = np.array([0.0, 0.0])
    back = np.array([MOUTH_LENGTH, 0.0])
    t1a, t1b, m1 = fillet(lip, C1, C2, R1)
    t2a, t2b, m2 = fillet(C1, C2, back, R2)
    pts = []
    pts += segment_points(lip, t1a, SPACING)
    pts += arc_points(t1a, t1b, m1, R1, SPACING)
    pts += segment_points(t1b, t2a, SPACING)
    pts += arc_points(t2a, t2b, m2, R2, SPACING)
    pts += segment_points(t2b, back, SPACING)
    pts.append(back)
    return np.array(pts)


def sn_to_bucket():
    """Returns f(points_sn) -> (x, z) bucket-frame coordinates, and the pivot in (s, n)."""
    pivot = TIP_RADIUS * np.array([math.cos(PIVOT_ANGLE), math.sin(PIVOT_ANGLE)])
    ex = -pivot / TIP_RADIUS                    # pivot -> lip
    ez = np.array([-ex[1], ex[0]])
    if (np.array([0.5 * MOUTH_LENGTH, DEPTH]) - pivot) @ ez < 0:  # shell on the +z side
        ez = -ez

    def f(p):
        d = np.asarray(p, dtype=float) - pivot
        out = np.stack([d @ ex, d @ ez], axis=-1)
        out[np.abs(out) < 1e-12] = 0.0
        return out
    return f, pivot


# ---------------------------------------------------------------------------------------------
# Mesh assembly
# ---------------------------------------------------------------------------------------------
class Mesh:
    def __init__(self):
        self.v = []
        self.t = []

    def add_vertex(self, p):
        self.v.append(np.asarray(p, dtype=float))
        return len(self.v) - 1

    def add_triangle(self, i, j, k, outward):
        """Adds (i, j, k), flipped if needed so that the normal points along `outward`."""
        a, b, c = self.v[i], self.v[j], self.v[k]
        n = np.cross(b - a, c - a)
        if np.linalg.norm(n) < 1e-14:
            raise ValueError("degenerate triangle")
        self.t.append((i, j, k) if n @ outward > 0 else (i, k, j))

    def arrays(self):
        return np.array(self.v), np.array(self.t, dtype=np.int64)


def build_bucket(teeth):
    to_b, _ = sn_to_bucket()
    prof = to_b(profile_sn())                       # (P, 2): x, z in the bucket frame
    lip_xz, back_xz = prof[0], prof[-1]
    m = Mesh()
    ys = np.linspace(-0.5 * WIDTH, 0.5 * WIDTH, WIDTH_DIVISIONS + 1)
    P = len(prof)
    # Cavity centre line (for outward tests): centroid of the closed cross-section polygon.
    n_chord = max(1, int(math.ceil(np.linalg.norm(back_xz - lip_xz) / SPACING - 1e-9)))
    chord = [back_xz + (lip_xz - back_xz) * k / n_chord for k in range(1, n_chord)]
    section = np.vstack([prof, np.array(chord).reshape(-1, 2)])   # closed loop, convex
    centre_xz = polygon_centroid(section)

    # Wrapper: grid of profile x width stations.
    grid = np.empty((P, len(ys)), dtype=np.int64)
    for i in range(P):
        for j, y in enumerate(ys):
            grid[i, j] = m.add_vertex((prof[i, 0], y, prof[i, 1]))
    for i in range(P - 1):
        mid_xz = 0.5 * (prof[i] + prof[i + 1])
        out = np.array([mid_xz[0] - centre_xz[0], 0.0, mid_xz[1] - centre_xz[1]])
        for j in range(len(ys) - 1):
            a, b, c, d = grid[i, j], grid[i + 1, j], grid[i + 1, j + 1], grid[i, j + 1]
            m.add_triangle(a, b, c, out)
            m.add_triangle(a, c, d, out)

    # Side plates: concentric rings around the section centroid; the outer ring is the wrapper
    # edge (shared vertices) followed by the strike-line points from the back edge to the lip.
    for side, j_edge in ((-1.0, 0), (1.0, len(ys) - 1)):
        y = ys[j_edge]
        outward = np.array([0.0, side, 0.0])
        outer = [int(grid[i, j_edge]) for i in range(P)]
        outer += [m.add_vertex((p[0], y, p[1])) for p in chord]
        rings = [outer]
        for r in range(1, SIDE_RINGS):
            f = 1.0 - r / SIDE_RINGS
            rings.append([m.add_vertex((centre_xz[0] + f * (m.v[k][0] - centre_xz[0]), y,
                                        centre_xz[1] + f * (m.v[k][2] - centre_xz[1])))
                          for k in outer])
        c = m.add_vertex((centre_xz[0], y, centre_xz[1]))
        nloop = len(outer)
        for r in range(len(rings) - 1):
            o, i_ = rings[r], rings[r + 1]
            for k in range(nloop):
                k1 = (k + 1) % nloop
                m.add_triangle(o[k], o[k1], i_[k1], outward)
                m.add_triangle(o[k], i_[k1], i_[k], outward)
        inner = rings[-1]
        for k in range(nloop):
            m.add_triangle(inner[k], inner[(k + 1) % nloop], c, outward)

    shell_triangles = len(m.t)
    # Teeth: closed wedges continuing the bottom plate beyond the lip.
    tooth_tip = None
    if teeth:
        d2 = prof[1] - prof[0]                   # lip -> into the bottom plate
        d2 = d2 / np.linalg.norm(d2)
        fwd = np.array([-d2[0], 0.0, -d2[1]])   # out of the lip, along the bottom plate
        nrm = np.array([-fwd[2], 0.0, fwd[0]])  # in the profile plane, normal to the plate
        lip3 = lambda y: np.array([lip_xz[0], y, lip_xz[1]])
        for y0 in TEETH_Y:
            base_c = lip3(y0) - TOOTH_OVERLAP * fwd
            tip_c = lip3(y0) + TOOTH_LENGTH * fwd
            hb, wb, wt = 0.5 * TOOTH_BASE_THICKNESS, 0.5 * TOOTH_BASE_WIDTH, 0.5 * TOOTH_TIP_WIDTH
            ey = np.array([0.0, 1.0, 0.0])
            q = [m.add_vertex(base_c + sy * wb * ey + sn * hb * nrm)
                 for sy, sn in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
            e = [m.add_vertex(tip_c + sy * wt * ey) for sy in (-1, 1)]
            centroid = np.mean([m.v[k] for k in q + e], axis=0)
            faces = [(q[0], q[1], q[2]), (q[0], q[2], q[3]),      # back (base) face
                     (q[0], q[1], e[1]), (q[0], e[1], e[0]),      # -n face
                     (q[3], q[2], e[1]), (q[3], e[1], e[0]),      # +n face
                     (q[0], q[3], e[0]), (q[1], q[2], e[1])]      # side faces
            for f in faces:
                fc = np.mean([m.v[k] for k in f], axis=0)
                m.add_triangle(*f, fc - centroid)
            if abs(y0) < 1e-12:
                tooth_tip = tip_c
    V, T = m.arrays()
    rim = {"lip": lip_xz, "back": back_xz, "chord": np.array(chord), "ys": ys}
    return V, T, shell_triangles, rim, section, tooth_tip


def polygon_centroid(p):
    x, z = p[:, 0], p[:, 1]
    x1, z1 = np.roll(x, -1), np.roll(z, -1)
    cr = x * z1 - x1 * z
    a = 0.5 * cr.sum()
    return np.array([((x + x1) * cr).sum() / (6 * a), ((z + z1) * cr).sum() / (6 * a)])


def polygon_area(p):
    x, z = p[:, 0], p[:, 1]
    return 0.5 * abs((x * np.roll(z, -1) - np.roll(x, -1) * z).sum())


# ---------------------------------------------------------------------------------------------
# Checks and capacities
# ---------------------------------------------------------------------------------------------
def edge_check(T, closed):
    """Every interior edge must be used once in each direction (consistent winding); returns the
    number of boundary edges. With closed=True there must be none."""
    directed = {}
    for a, b, c in T:
        for e in ((a, b), (b, c), (c, a)):
            if e in directed:
                raise AssertionError(f"edge {e} used twice in the same direction (winding)")
            directed[e] = True
    boundary = 0
    for (a, b) in directed:
        if (b, a) not in directed:
            boundary += 1
    if closed and boundary:
        raise AssertionError(f"{boundary} boundary edges on a surface that should be closed")
    return boundary


def signed_volume(V, T):
    a, b, c = V[T[:, 0]], V[T[:, 1]], V[T[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def struck_volume(V, T, shell_triangles, rim):
    """Closes the bucket surface with the strike plane and integrates (divergence theorem)."""
    Vs, Ts = V, T[:shell_triangles]
    lookup = {tuple(np.round(p, 12)): k for k, p in enumerate(Vs)}

    def idx(x, y, z):
        return lookup[tuple(np.round(np.array([x, y, z]), 12))]
    ys = rim["ys"]
    lip, back, chord = rim["lip"], rim["back"], rim["chord"]
    loop = [idx(lip[0], y, lip[1]) for y in ys]                       # lip, -y -> +y
    loop += [idx(p[0], ys[-1], p[1]) for p in chord[::-1]]           # +y side, lip -> back
    loop += [idx(back[0], y, back[1]) for y in ys[::-1]]             # back edge, +y -> -y
    loop += [idx(p[0], ys[0], p[1]) for p in chord]                  # -y side, back -> lip
    cen = Vs[loop].mean(axis=0)
    Vc = np.vstack([Vs, cen])
    c = len(Vs)
    cap = []
    # The cap's outward normal points out of the mouth: its orientation must make each rim edge
    # run opposite to the shell's use of it. Pick the orientation from the first rim edge.
    shell_dir = set((int(a), int(b)) for t in Ts for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])))
    forward = (loop[1], loop[0]) in shell_dir
    for k in range(len(loop)):
        a, b = loop[k], loop[(k + 1) % len(loop)]
        cap.append((a, b, c) if forward else (b, a, c))
    Tc = np.vstack([Ts, np.array(cap)])
    edge_check(Tc, closed=True)
    vol = signed_volume(Vc, Tc)
    mouth_normal = np.cross(Vc[cap[0][1]] - Vc[cap[0][0]], Vc[cap[0][2]] - Vc[cap[0][0]])
    return vol, mouth_normal / np.linalg.norm(mouth_normal)


def heap_volume(length, width):
    """SAE J296 1:1 heap on a rectangular opening (a hip roof with 45 degree slopes)."""
    a, b = max(length, width), min(length, width)
    return b * b * a / 4.0 - b ** 3 / 12.0


def heap_volume_numeric(length, width, n=2000):
    s = (np.arange(n) + 0.5) / n
    x, y = np.meshgrid(s * length, s * width, indexing="ij")
    h = np.minimum.reduce([x, length - x, y, width - y])   # height = distance to the rim (1:1)
    return float(h.sum() * (length / n) * (width / n))


# ---------------------------------------------------------------------------------------------
# Output
# ---------------------------------------------------------------------------------------------
def write_stl(path, V, T, name, double_sided=False):
    tris = V[T]
    if double_sided:
        tris = np.concatenate([tris, tris[:, ::-1, :]])
    nrm = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    rec = np.zeros(len(tris), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    rec["n"] = nrm
    rec["v"] = tris
    header = f"soil_dem {name} (scripts/generate_bucket.py), m".encode()[:80].ljust(80, b" ")
    with open(path, "wb") as f:
        f.write(header)
        f.write(struct.pack("<I", len(tris)))
        f.write(rec.tobytes())
    return len(tris)


def fmt(x):
    s = f"{x:.6f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def box_inertia(m, lx, ly, lz):
    return (m * (ly ** 2 + lz ** 2) / 12, m * (lx ** 2 + lz ** 2) / 12, m * (lx ** 2 + ly ** 2) / 12)


def urdf_text(design, bucket_com, tooth_tip):
    def inertial(m, xyz, ixx, iyy, izz):
        return (f'    <inertial>\n      <origin xyz="{" ".join(fmt(v) for v in xyz)}" rpy="0 0 0"/>\n'
                f'      <mass value="{fmt(m)}"/>\n'
                f'      <inertia ixx="{fmt(ixx)}" ixy="0" ixz="0" iyy="{fmt(iyy)}" iyz="0" izz="{fmt(izz)}"/>\n'
                f'    </inertial>\n')

    def box_visual(xyz, size, color):
        return (f'    <visual>\n      <origin xyz="{" ".join(fmt(v) for v in xyz)}" rpy="0 0 0"/>\n'
                f'      <geometry><box size="{" ".join(fmt(v) for v in size)}"/></geometry>\n'
                f'      <material name="{color}"/>\n    </visual>\n')

    def joint(name, parent, child, xyz, pitch):
        lo, hi, eff, vel = JOINT_LIMITS[name]
        return (f'  <joint name="{name}" type="revolute">\n'
                f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
                f'    <origin xyz="{" ".join(fmt(v) for v in xyz)}" rpy="0 {fmt(pitch)} 0"/>\n'
                f'    <axis xyz="0 -1 0"/>\n'
                f'    <limit lower="{fmt(lo)}" upper="{fmt(hi)}" effort="{fmt(eff)}" velocity="{fmt(vel)}"/>\n'
                f'  </joint>\n')

    mesh = f"package://soil_dem/urdf/meshes/bucket_{design}"
    bl, sl = BOOM_LENGTH, STICK_LENGTH
    teeth_note = ""
    if tooth_tip is not None:
        teeth_note = (f"\n     Teeth: {len(TEETH_Y)} wedges protruding {fmt(TOOTH_LENGTH)} m beyond the lip; the middle "
                      f"tooth tip is at ({fmt(tooth_tip[0])}, 0, {fmt(tooth_tip[2])}) in the bucket frame.")
    return f"""<?xml version="1.0"?>
<!-- Generated by scripts/generate_bucket.py; edit the script, not this file.
     Excavator arm (~20 t class: boom {fmt(bl)} m, stick {fmt(sl)} m, bucket tip radius {fmt(TIP_RADIUS)} m) with the
     {design} bucket ({fmt(WIDTH)} m wide). The arm moves in the x-z plane of `base`; all joints turn about -y
     (positive = counter-clockwise seen with x right, z up). The bucket link origin is the bucket pivot;
     bucket_tip is the middle of the cutting edge (lip). See docs/bucket.md.{teeth_note} -->
<robot name="excavator_{design}">
  <material name="yellow"><color rgba="0.95 0.75 0.1 1"/></material>
  <material name="steel"><color rgba="0.45 0.45 0.48 1"/></material>

  <link name="base">
{box_visual((-0.6, 0, 1.45), (3.0, 2.5, 1.1), "yellow")}  </link>

{joint("boom_joint", "base", "boom", BOOM_FOOT, 0.0)}
  <link name="boom">
{inertial(1750.0, (bl / 2, 0, 0), *box_inertia(1750.0, bl, 0.5, 0.6))}{box_visual((bl / 2, 0, 0), (bl, 0.5, 0.6), "yellow")}  </link>

{joint("stick_joint", "boom", "stick", (bl, 0, 0), STICK_PITCH)}
  <link name="stick">
{inertial(850.0, (sl / 2, 0, 0), *box_inertia(850.0, sl, 0.35, 0.4))}{box_visual((sl / 2, 0, 0), (sl, 0.35, 0.4), "yellow")}  </link>

{joint("bucket_joint", "stick", "bucket", (sl, 0, 0), BUCKET_PITCH)}
  <link name="bucket">
{inertial(BUCKET_MASS, bucket_com, *box_inertia(BUCKET_MASS, 1.3, WIDTH, 0.9))}    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="{mesh}_visual.stl" scale="1 1 1"/></geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="{mesh}.stl" scale="1 1 1"/></geometry>
    </collision>
  </link>

  <joint name="bucket_tip_joint" type="fixed">
    <parent link="bucket"/>
    <child link="bucket_tip"/>
    <origin xyz="{fmt(TIP_RADIUS)} 0 0" rpy="0 0 0"/>
  </joint>
  <link name="bucket_tip"/>
</robot>
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="print only, write nothing")
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."),
                    help="package root (default: the folder above scripts/)")
    args = ap.parse_args()
    root = os.path.abspath(args.root)

    results = {}
    for design, teeth in (("plain", False), ("teeth", True)):
        V, T, nshell, rim, section, tooth_tip = build_bucket(teeth)
        boundary = edge_check(T[:nshell], closed=False)
        if teeth:
            # every wedge is a closed surface of its own
            for k in range(len(TEETH_Y)):
                edge_check(T[nshell + 8 * k: nshell + 8 * (k + 1)], closed=True)
        struck, mouth_normal = struck_volume(V, T, nshell, rim)
        area = polygon_area(section)
        if abs(struck - area * WIDTH) > 1e-9:
            raise AssertionError(f"struck volume {struck} != section area x width {area * WIDTH}")
        mouth = float(np.linalg.norm(rim["back"] - rim["lip"]))
        heap = heap_volume(mouth, WIDTH)
        heap_num = heap_volume_numeric(mouth, WIDTH)
        com_xz = polygon_centroid(section)
        results[design] = dict(V=V, T=T, nshell=nshell, struck=struck, heap=heap, heap_num=heap_num,
                               mouth=mouth, boundary=boundary, tooth_tip=tooth_tip,
                               com=(com_xz[0], 0.0, com_xz[1]), mouth_normal=mouth_normal,
                               rim=rim)

    r = results["plain"]
    lip, back = r["rim"]["lip"], r["rim"]["back"]
    print("soil_dem bucket (scripts/generate_bucket.py)")
    print(f"  width {WIDTH:.3f} m, tip radius (pivot -> lip) {TIP_RADIUS:.3f} m, mouth (lip -> back edge) {r['mouth']:.4f} m")
    print(f"  bucket frame: lip ({lip[0]:.4f}, y, {lip[1]:.4f}), back edge ({back[0]:.4f}, y, {back[1]:.4f}),"
          f" mouth normal ({r['mouth_normal'][0]:.4f}, {r['mouth_normal'][1]:.4f}, {r['mouth_normal'][2]:.4f})")
    print(f"  SAE J296 struck capacity: {r['struck']:.4f} m3 (strike plane lip -> back edge)")
    print(f"  SAE J296 heap (1:1):      {r['heap']:.4f} m3 (numeric check {r['heap_num']:.4f})")
    print(f"  SAE J296 heaped capacity: {r['struck'] + r['heap']:.4f} m3")
    for design, d in results.items():
        V, T = d["V"], d["T"]
        lo, hi = V.min(axis=0), V.max(axis=0)
        print(f"  {design}: {len(T)} triangles ({d['nshell']} shell+sides, {len(T) - d['nshell']} teeth),"
              f" {len(V)} vertices, {d['boundary']} open (mouth) edges")
        print(f"    bbox min ({lo[0]:.6f}, {lo[1]:.6f}, {lo[2]:.6f}) max ({hi[0]:.6f}, {hi[1]:.6f}, {hi[2]:.6f})")
        if d["tooth_tip"] is not None:
            t = d["tooth_tip"]
            print(f"    middle tooth tip ({t[0]:.6f}, 0, {t[2]:.6f}), radius {np.linalg.norm(t):.4f} m")

    if args.check:
        return 0
    mesh_dir = os.path.join(root, "urdf", "meshes")
    os.makedirs(mesh_dir, exist_ok=True)
    for design, d in results.items():
        write_stl(os.path.join(mesh_dir, f"bucket_{design}.stl"), d["V"], d["T"], f"bucket_{design} collision")
        write_stl(os.path.join(mesh_dir, f"bucket_{design}_visual.stl"), d["V"], d["T"],
                  f"bucket_{design} visual", double_sided=True)
        with open(os.path.join(root, "urdf", f"excavator_{design}.urdf"), "w") as f:
            f.write(urdf_text(design, d["com"], d["tooth_tip"]))
    print(f"  wrote urdf/excavator_{{plain,teeth}}.urdf and urdf/meshes/bucket_{{plain,teeth}}{{,_visual}}.stl under {root}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
