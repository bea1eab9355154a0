#!/usr/bin/env python3
"""Writes the small demo meshes in assets/meshes (one per supported file format).

Run from the repository root: python3 tools/gen_assets.py
"""
import json, math, struct, base64

def icosphere(n):
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    norm = lambda p: tuple(c / math.sqrt(sum(x * x for x in p)) for c in p)
    v = [norm(p) for p in v]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6),
         (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(n):
        cache, nf = {}, []
        def mid(a, b):
            k = (min(a, b), max(a, b))
            if k not in cache:
                v.append(norm(tuple((x + y) / 2 for x, y in zip(v[a], v[b]))))
                cache[k] = len(v) - 1
            return cache[k]
        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = nf
    return v, f

def terrain(n, size, amp):
    v, f = [], []
    for k in range(n + 1):
        for i in range(n + 1):
            x, z = size * (i / n - 0.5), size * (k / n - 0.5)
            u, w = x / size * 2 * math.pi, z / size * 2 * math.pi
            y = amp * (0.5 * math.sin(3 * u) * math.cos(2 * w) + 0.3 * math.sin(7 * u + 5 * w))
            v.append((x, y, z))
    for k in range(n):
        for i in range(n):
            a, b, c, d = k * (n + 1) + i, k * (n + 1) + i + 1, (k + 1) * (n + 1) + i + 1, (k + 1) * (n + 1) + i
            f.append((a, d, c, b))  # quads, wound with +y normals; loaders fan them
    return v, f

def write_obj(path, v, f):
    with open(path, "w") as out:
        out.write("# unit icosphere, 3 subdivisions (bevy_mesh_fire demo asset)\n")
        for p in v:
            out.write("v %.7f %.7f %.7f\n" % p)
        for t in f:
            out.write("f " + " ".join(str(i + 1) for i in t) + "\n")

def write_ply(path, v, f):
    with open(path, "w") as out:
        out.write("ply\nformat ascii 1.0\ncomment bumpy terrain (bevy_mesh_fire demo asset)\n")
        out.write("element vertex %d\nproperty float x\nproperty float y\nproperty float z\n" % len(v))
        out.write("element face %d\nproperty list uchar int vertex_indices\nend_header\n" % len(f))
        for p in v:
            out.write("%.6f %.6f %.6f\n" % p)
        for q in f:
            out.write("%d %s\n" % (len(q), " ".join(map(str, q))))

def write_glb(path, v, f):
    pos = b"".join(struct.pack("<3f", *p) for p in v)
    idx = b"".join(struct.pack("<3I", *t) for t in f)
    blob = pos + idx
    lo = [min(p[i] for p in v) for i in range(3)]
    hi = [max(p[i] for p in v) for i in range(3)]
    doc = {
        "asset": {"version": "2.0", "generator": "bevy_mesh_fire tools/gen_assets.py"},
        "buffers": [{"byteLength": len(blob)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(pos), "target": 34962},
                        {"buffer": 0, "byteOffset": len(pos), "byteLength": len(idx), "target": 34963}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(v), "type": "VEC3", "min": lo, "max": hi},
                      {"bufferView": 1, "componentType": 5125, "count": 3 * len(f), "type": "SCALAR"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0,
    }
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    blob += b"\0" * (-len(blob) % 4)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(blob), 0x004E4942) + blob
    with open(path, "wb") as out:
        out.write(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)

def cube(n):
    v, f = [], []
    sides = [((1, 0, 0), (0, 1, 0), (0, 0, 1)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)), ((0, 1, 0), (0, 0, 1), (1, 0, 0)),
             ((0, -1, 0), (1, 0, 0), (0, 0, 1)), ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (0, 1, 0), (1, 0, 0))]
    for nrm, u, w in sides:
        base = len(v)
        for j in range(n + 1):
            for i in range(n + 1):
                a, b = i / n - 0.5, j / n - 0.5
                v.append(tuple(0.5 * nrm[k] + a * u[k] + b * w[k] for k in range(3)))
        for j in range(n):
            for i in range(n):
                p = lambda i, j: base + j * (n + 1) + i
                f += [(p(i, j), p(i + 1, j), p(i + 1, j + 1)), (p(i, j), p(i + 1, j + 1), p(i, j + 1))]
    return v, f

write_obj("assets/meshes/icosphere.obj", *icosphere(3))
write_ply("assets/meshes/terrain.ply", *terrain(32, 4.0, 0.4))
write_glb("assets/meshes/crate.glb", *cube(6))
