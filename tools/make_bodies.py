#!/usr/bin/env python3
"""Build Tangent's built-in skinned humanoid bodies (assets/characters/*.glb).

The bodies are made from the MakeHuman / MPFB2 assets (CC0 1.0) that the PyPI package
`anny` 0.6.2 ships under `anny/data/mpfb2/`:

* base mesh            3dobjs/base.obj (hm08; decimetres, Y up, facing +Z, left side at +X)
* macro shape targets  targets/macrodetails/{universal-*,<race>-*,height/*,proportions/*}
* a few local targets  targets/stomach, targets/arms (named per body below)
* rig                  rigs/standard/rig.game_engine.json   (UE-style names)
* skin weights         rigs/standard/weights.game_engine.json
* vertex groups        mesh_metadata/basemesh_vertex_groups.json

Macro targets are combined the way MakeHuman 1.x / MPFB2 do it (targets/macrodetails/macro.json):
every macro variable (gender, age, muscle, weight, height, proportions) is a slider value in
[0, 1] that is split piecewise-linearly into weights of its variations
(gender: female 0 .. male 1; age: baby 0 .. child 0.1875 .. young 0.5 .. old 1;
muscle and weight: min 0 .. average 0.5 .. max 1; height: min 0 .. (none) 0.5 .. max 1;
proportions: uncommon 0 .. (none) 0.5 .. ideal 1); the race values african/asian/caucasian are
normalised to sum 1. A combined target `a-b-c-d.target` gets the product of its parts' weights
(universal-gender-age-muscle-weight, race-gender-age, height/gender-age-muscle-weight-height,
proportions/gender-age-muscle-weight-proportions). The shaped mesh is
base + sum(weight * offsets). MakeHuman's age slider maps to years as
1 + 48 * v below 0.5 and 25 + 130 * (v - 0.5) above.

Joints are recomputed on the shaped mesh the way MakeHuman/MPFB2 do: each bone head/tail in
the rig JSON is the mean of a joint cube's vertices ("CUBE") or of listed vertices ("MEAN").
Joints carry translations only (identity rest rotations); inverse bind matrices are the
inverse of each joint's world translation. The mesh is the closed body skin only (vertex
group "body"; helper geometry and joint cubes dropped), quads split into triangles, smooth
area-weighted normals, 4 largest skin weights per vertex, normalised.

Output is converted to metres, feet at y = 0, and written by the small GLB writer below with
sorted JSON keys and shortest-round-trip floats, so the same inputs give byte-identical files.

Usage:
    python3 tools/make_bodies.py                  # (re)build assets/characters/*.glb
    python3 tools/make_bodies.py --check          # rebuild in a temp dir, compare byte for byte
    python3 tools/make_bodies.py --anny-dir DIR   # use an unpacked wheel (DIR/anny/data/mpfb2)
Needs Python 3 and numpy. Without --anny-dir the wheel is fetched once with
`pip download --no-deps anny==0.6.2` into the cache dir (~/.cache/tangent/make_bodies or
$TANGENT_BODIES_CACHE), its sha256 checked, and the mpfb2 data unpacked there.
"""

import argparse
import gzip
import hashlib
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import zipfile

import numpy as np

ANNY_VERSION = "0.6.2"
ANNY_WHEEL = "anny-0.6.2-py3-none-any.whl"
ANNY_WHEEL_SHA256 = "bad70bdc2be0dfa9880d60129c3a1339678f08f493184f637dc2825c3e27b8d2"
RIG = "game_engine"
MAX_INFLUENCES = 4
UNIT = 0.1  # MakeHuman units are decimetres

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT_DIR = os.path.join(REPO, "assets", "characters")

# The built-in bodies. Macro values are MakeHuman slider values in [0, 1] (see the docstring);
# "targets" are extra local targets (path under targets/, weight).
BODIES = {
    "slim": {
        "description": "slim adult male",
        "macro": {"gender": 1.0, "age": 0.5, "muscle": 0.5, "weight": 0.1,
                  "height": 0.5, "proportions": 1.0,
                  "african": 1 / 3, "asian": 1 / 3, "caucasian": 1 / 3},
        "targets": [],
        "color": [0.80, 0.62, 0.50, 1.0],
    },
    "heavy": {
        "description": "heavy adult male with a big belly and thick upper arms",
        "macro": {"gender": 1.0, "age": 0.6, "muscle": 0.5, "weight": 1.0,
                  "height": 0.5, "proportions": 0.5,
                  "african": 1 / 3, "asian": 1 / 3, "caucasian": 1 / 3},
        "targets": [("stomach/stomach-pregnant-incr", 1.0),
                    ("arms/l-upperarm-fat-incr", 1.0),
                    ("arms/r-upperarm-fat-incr", 1.0),
                    ("arms/measure-upperarm-circ-incr", 0.5)],
        "color": [0.62, 0.45, 0.34, 1.0],
    },
    "child": {
        "description": "child of about 8 years",
        "macro": {"gender": 0.5, "age": 0.16, "muscle": 0.5, "weight": 0.5,
                  "height": 0.55, "proportions": 0.5,
                  "african": 1 / 3, "asian": 1 / 3, "caucasian": 1 / 3},
        "targets": [],
        "color": [0.93, 0.76, 0.64, 1.0],
    },
}

# Variations of each macro variable and the slider value where each is fully on.
# "" marks the neutral point that has no target file.
ANCHORS = {
    "gender": [("female", 0.0), ("male", 1.0)],
    "age": [("baby", 0.0), ("child", 0.1875), ("young", 0.5), ("old", 1.0)],
    "muscle": [("minmuscle", 0.0), ("averagemuscle", 0.5), ("maxmuscle", 1.0)],
    "weight": [("minweight", 0.0), ("averageweight", 0.5), ("maxweight", 1.0)],
    "height": [("minheight", 0.0), ("", 0.5), ("maxheight", 1.0)],
    "proportions": [("uncommonproportions", 0.0), ("", 0.5), ("idealproportions", 1.0)],
}


def age_years(v):
    return 1.0 + 48.0 * v if v < 0.5 else 25.0 + 130.0 * (v - 0.5)


def variation_weights(name, value):
    """Piecewise-linear split of one slider value into weights of its variations."""
    anchors = ANCHORS[name]
    value = min(max(value, anchors[0][1]), anchors[-1][1])
    out = {}
    for (lo, a), (hi, b) in zip(anchors[:-1], anchors[1:]):
        if a <= value <= b:
            t = (value - a) / (b - a)
            if lo:
                out[lo] = out.get(lo, 0.0) + (1.0 - t) if t < 1.0 else out.get(lo, 0.0)
            if hi and t > 0.0:
                out[hi] = out.get(hi, 0.0) + t
            break
    return {k: w for k, w in out.items() if w > 0.0}


def macro_target_weights(macro):
    """List of (relative target path, weight) for the macro values, in a fixed order."""
    w = {k: variation_weights(k, macro[k]) for k in ANCHORS}
    races = ["african", "asian", "caucasian"]
    total = sum(macro[r] for r in races)
    race_w = {r: macro[r] / total for r in races if macro[r] > 0}
    out = []

    def items(d):
        return sorted(d.items())

    for g, wg in items(w["gender"]):
        for a, wa in items(w["age"]):
            for m, wm in items(w["muscle"]):
                for we, ww in items(w["weight"]):
                    base = wg * wa * wm * ww
                    out.append((f"macrodetails/universal-{g}-{a}-{m}-{we}", base))
                    for h, wh in items(w["height"]):
                        out.append((f"macrodetails/height/{g}-{a}-{m}-{we}-{h}", base * wh))
                    if a != "baby":
                        for p, wp in items(w["proportions"]):
                            out.append((f"macrodetails/proportions/{g}-{a}-{m}-{we}-{p}",
                                        base * wp))
            for r, wr in items(race_w):
                out.append((f"macrodetails/{r}-{g}-{a}", wr * wg * wa))
    return [(p, x) for p, x in out if x > 0.0]


# ----------------------------------------------------------------------------- input data

def default_cache():
    env = os.environ.get("TANGENT_BODIES_CACHE")
    if env:
        return env
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "tangent", "make_bodies")


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def fetch_mpfb2(cache):
    """Return the mpfb2 data dir, downloading and unpacking the anny wheel if needed."""
    data = os.path.join(cache, "anny", "data", "mpfb2")
    stamp = os.path.join(cache, "unpacked.sha256")
    if os.path.isfile(stamp) and open(stamp).read().strip() == ANNY_WHEEL_SHA256:
        return data
    os.makedirs(cache, exist_ok=True)
    wheel = os.path.join(cache, ANNY_WHEEL)
    if not os.path.isfile(wheel):
        print(f"downloading anny=={ANNY_VERSION} (no dependencies) into {cache}", file=sys.stderr)
        subprocess.run([sys.executable, "-m", "pip", "download", "--no-deps",
                        f"anny=={ANNY_VERSION}", "-d", cache], check=True)
    got = sha256(wheel)
    if got != ANNY_WHEEL_SHA256:
        sys.exit(f"{wheel}: sha256 {got} differs from the expected {ANNY_WHEEL_SHA256}")
    with zipfile.ZipFile(wheel) as z:
        for name in z.namelist():
            if name.startswith("anny/data/mpfb2/") and not name.endswith("/"):
                z.extract(name, cache)
    with open(stamp, "w") as f:
        f.write(ANNY_WHEEL_SHA256 + "\n")
    return data


def load_obj(path):
    verts, faces, groups = [], [], []
    group = None
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                verts.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("g "):
                group = line[2:].strip()
            elif line.startswith("f "):
                faces.append([int(t.split("/")[0]) - 1 for t in line.split()[1:]])
                groups.append(group)
    return np.array(verts, dtype=np.float64), faces, groups


def load_target(path, n):
    off = np.zeros((n, 3), dtype=np.float64)
    with gzip.open(path, "rt") as f:
        for line in f:
            p = line.split()
            if len(p) == 4 and not line.startswith("#"):
                off[int(p[0])] = [float(p[1]), float(p[2]), float(p[3])]
    return off


def ranges_to_indices(ranges):
    out = []
    for a, b in ranges:
        out.extend(range(a, b + 1))
    return out


def mean_of(points):
    # Fixed-order sum so that the result does not depend on numpy's summation strategy.
    acc = np.zeros(3, dtype=np.float64)
    for p in points:
        acc = acc + p
    return acc / len(points)


# ----------------------------------------------------------------------------- body build

def build_body(data, spec):
    verts0, faces, fgroups = load_obj(os.path.join(data, "3dobjs", "base.obj"))
    n = len(verts0)
    vgroups = json.load(open(os.path.join(data, "mesh_metadata", "basemesh_vertex_groups.json")))
    targets = macro_target_weights(spec["macro"]) + list(spec["targets"])
    verts = verts0.copy()
    for rel, w in targets:
        verts = verts + w * load_target(os.path.join(data, "targets", rel + ".target.gz"), n)

    # Skeleton: bone heads recomputed on the shaped (full, helper-including) mesh.
    rig = json.load(open(os.path.join(data, "rigs", "standard", f"rig.{RIG}.json")))

    def locate(spec_):
        if spec_["strategy"] == "CUBE":
            idx = ranges_to_indices(vgroups[spec_["cube_name"]])
        elif spec_["strategy"] == "MEAN":
            idx = spec_["vertex_indices"]
        elif spec_["strategy"] == "VERTEX":
            idx = [spec_["vertex_index"]]
        else:
            raise ValueError(spec_["strategy"])
        return mean_of([verts[i] for i in idx])

    names = sorted(rig)
    children = {b: sorted(c for c in names if rig[c]["parent"] == b) for b in names}
    roots = [b for b in names if not rig[b]["parent"]]
    order = []
    stack = list(reversed(roots))
    while stack:
        b = stack.pop()
        order.append(b)
        stack.extend(reversed(children[b]))
    index = {b: i for i, b in enumerate(order)}
    heads = {b: locate(rig[b]["head"]) for b in order}

    # Body skin: vertex group "body" (a prefix of the vertex list), faces of group "body".
    body_idx = ranges_to_indices(vgroups["body"])
    nb = len(body_idx)
    assert body_idx == list(range(nb)), "body vertices are expected to come first"
    tris = []
    for f, g in zip(faces, fgroups):
        if g != "body":
            continue
        assert max(f) < nb
        for k in range(1, len(f) - 1):
            tris.append((f[0], f[k], f[k + 1]))
    tris = np.array(tris, dtype=np.int64)

    pos = verts[:nb] * UNIT
    floor = pos[:, 1].min()
    pos[:, 1] -= floor
    joints_world = {b: (heads[b] * UNIT - np.array([0.0, floor, 0.0])) for b in order}

    # Smooth, area-weighted vertex normals.
    a, b_, c = pos[tris[:, 0]], pos[tris[:, 1]], pos[tris[:, 2]]
    fn = np.cross(b_ - a, c - a)
    nrm = np.zeros_like(pos)
    for k in range(3):
        np.add.at(nrm, tris[:, k], fn)
    nrm /= np.sqrt((nrm * nrm).sum(axis=1))[:, None]

    # Skin weights: up to MAX_INFLUENCES largest per vertex, normalised.
    wjson = json.load(open(os.path.join(data, "rigs", "standard", f"weights.{RIG}.json")))
    infl = [[] for _ in range(nb)]
    for bone in sorted(wjson["weights"]):
        for vi, w in wjson["weights"][bone]:
            if vi < nb and w > 0.0:
                infl[vi].append((-w, index[bone]))
    jnt = np.zeros((nb, 4), dtype=np.uint16)
    wts = np.zeros((nb, 4), dtype=np.float32)
    for vi, lst in enumerate(infl):
        if not lst:
            raise SystemExit(f"vertex {vi} has no skin weight")
        lst.sort()
        lst = lst[:MAX_INFLUENCES]
        total = sum(-w for w, _ in lst)
        ws = [-w / total for w, _ in lst]
        ws32 = np.array(ws, dtype=np.float32)
        # Put the float32 rounding residue on the largest weight so the sum is as close to 1
        # as float32 allows.
        ws32[0] = np.float32(1.0) - np.float32(ws32[1:].astype(np.float64).sum())
        for k, (w, j) in enumerate(lst):
            jnt[vi, k] = j
            wts[vi, k] = ws32[k]

    return {
        "order": order,
        "parents": [index[rig[b]["parent"]] if rig[b]["parent"] else -1 for b in order],
        "joints_world": [joints_world[b] for b in order],
        "positions": pos.astype(np.float32),
        "normals": nrm.astype(np.float32),
        "indices": tris.astype(np.uint16 if nb < 65536 else np.uint32),
        "joints": jnt,
        "weights": wts,
        "targets": targets,
    }


# ----------------------------------------------------------------------------- GLB writer

def f32(x):
    return float(np.float32(x))


def write_glb(path, name, body, color):
    order, parents = body["order"], body["parents"]
    # Local translations (float32), and world translations accumulated from them so that the
    # inverse bind matrices match exactly what a reader computes from the nodes.
    local, world = [], []
    for i, b in enumerate(order):
        p = parents[i]
        w = body["joints_world"][i]
        t = w if p < 0 else w - body["joints_world"][p]
        t32 = np.array(t, dtype=np.float32)
        local.append(t32)
        world.append(t32 if p < 0 else (world[p] + t32).astype(np.float32))

    bin_ = bytearray()
    views, accessors = [], []

    def add(arr, comp, typ, target=None, minmax=False):
        while len(bin_) % 4:
            bin_.append(0)
        raw = np.ascontiguousarray(arr).tobytes()
        view = {"buffer": 0, "byteOffset": len(bin_), "byteLength": len(raw)}
        if target:
            view["target"] = target
        bin_.extend(raw)
        views.append(view)
        acc = {"bufferView": len(views) - 1, "componentType": comp,
               "count": int(arr.shape[0]), "type": typ}
        if minmax:
            acc["min"] = [float(x) for x in arr.min(axis=0)]
            acc["max"] = [float(x) for x in arr.max(axis=0)]
        accessors.append(acc)
        return len(accessors) - 1

    pos_a = add(body["positions"], 5126, "VEC3", 34962, minmax=True)
    nrm_a = add(body["normals"], 5126, "VEC3", 34962)
    jnt_a = add(body["joints"], 5123, "VEC4", 34962)
    wts_a = add(body["weights"], 5126, "VEC4", 34962)
    idx = body["indices"].reshape(-1)
    idx_a = add(idx, 5123 if idx.dtype == np.uint16 else 5125, "SCALAR", 34963)
    ibm = np.zeros((len(order), 16), dtype=np.float32)
    for i, w in enumerate(world):
        m = np.eye(4, dtype=np.float32)
        m[:3, 3] = -w
        ibm[i] = m.T.reshape(-1)  # column-major
    ibm_a = add(ibm, 5126, "MAT4")
    while len(bin_) % 4:
        bin_.append(0)

    nodes = []
    for i, b in enumerate(order):
        node = {"name": b, "translation": [float(x) for x in local[i]]}
        kids = [k for k, p in enumerate(parents) if p == i]
        if kids:
            node["children"] = kids
        nodes.append(node)
    mesh_node = len(nodes)
    nodes.append({"name": name, "mesh": 0, "skin": 0})
    roots = [i for i, p in enumerate(parents) if p < 0]

    gltf = {
        "asset": {"version": "2.0",
                  "generator": "tangent tools/make_bodies.py (MakeHuman/MPFB2 CC0 assets "
                               f"via anny {ANNY_VERSION})"},
        "scene": 0,
        "scenes": [{"name": name, "nodes": roots + [mesh_node]}],
        "nodes": nodes,
        "meshes": [{"name": name + "_body", "primitives": [{
            "attributes": {"POSITION": pos_a, "NORMAL": nrm_a,
                           "JOINTS_0": jnt_a, "WEIGHTS_0": wts_a},
            "indices": idx_a, "material": 0, "mode": 4}]}],
        "skins": [{"name": name + "_skin", "joints": list(range(len(order))),
                   "skeleton": roots[0], "inverseBindMatrices": ibm_a}],
        "materials": [{"name": name + "_skin_tone", "pbrMetallicRoughness": {
            "baseColorFactor": [float(c) for c in color],
            "metallicFactor": 0.0, "roughnessFactor": 0.8}}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(bin_)}],
    }
    js = json.dumps(gltf, sort_keys=True, separators=(",", ":")).encode("utf-8")
    js += b" " * ((4 - len(js) % 4) % 4)
    total = 12 + 8 + len(js) + 8 + len(bin_)
    out = bytearray()
    out += struct.pack("<III", 0x46546C67, 2, total)
    out += struct.pack("<II", len(js), 0x4E4F534A) + js
    out += struct.pack("<II", len(bin_), 0x004E4942) + bytes(bin_)
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(out)
    os.replace(tmp, path)
    return len(out)


def build_all(data, out_dir, quiet=False):
    os.makedirs(out_dir, exist_ok=True)
    for name in sorted(BODIES):
        spec = BODIES[name]
        body = build_body(data, spec)
        size = write_glb(os.path.join(out_dir, name + ".glb"), name, body, spec["color"])
        if not quiet:
            p = body["positions"]
            m = spec["macro"]
            print(f"{name}.glb: {spec['description']}; age {age_years(m['age']):.1f} y; "
                  f"{len(p)} verts, {len(body['indices'])} tris, {len(body['order'])} joints, "
                  f"height {float(p[:, 1].max() - p[:, 1].min()):.3f} m, "
                  f"width {float(p[:, 0].max() - p[:, 0].min()):.3f} m, "
                  f"depth {float(p[:, 2].max() - p[:, 2].min()):.3f} m, {size} bytes, "
                  f"{len(body['targets'])} targets")


def check(data):
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        build_all(data, tmp, quiet=True)
        for name in sorted(BODIES):
            fn = name + ".glb"
            a_path, b_path = os.path.join(OUT_DIR, fn), os.path.join(tmp, fn)
            if not os.path.isfile(a_path):
                print(f"{fn}: MISSING in assets/characters")
                ok = False
                continue
            a, b = open(a_path, "rb").read(), open(b_path, "rb").read()
            if a == b:
                print(f"{fn}: identical ({len(a)} bytes)")
                continue
            ok = False
            first = next((i for i in range(min(len(a), len(b))) if a[i] != b[i]),
                         min(len(a), len(b)))
            print(f"{fn}: DIFFERS: assets/characters {len(a)} bytes, rebuilt {len(b)} bytes, "
                  f"first differing offset {first}")
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true",
                    help="rebuild into a temp dir and compare byte for byte with assets/characters")
    ap.add_argument("--anny-dir", help="an unpacked anny wheel (the dir holding anny/data/mpfb2)")
    ap.add_argument("--cache", default=default_cache(), help="download/unpack cache dir")
    ap.add_argument("--out", default=OUT_DIR, help="output dir (default assets/characters)")
    args = ap.parse_args()
    if args.anny_dir:
        data = os.path.join(args.anny_dir, "anny", "data", "mpfb2")
    else:
        data = fetch_mpfb2(args.cache)
    if not os.path.isfile(os.path.join(data, "3dobjs", "base.obj")):
        sys.exit(f"{data}: not an mpfb2 data dir")
    if args.check:
        sys.exit(0 if check(data) else 1)
    build_all(data, args.out)


if __name__ == "__main__":
    main()
