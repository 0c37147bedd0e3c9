"""Metrics and pictures for scripts/bench (run_bench.py uses them; REPORT.md defines them).

Detection: score_detection (issue 3's rule: same type, point IoU >= 0.5, one-to-one greedy by
IoU; the same as tests/testing/evaluation.h). Mesh: mesh_metrics (accuracy, completeness and
F-score at tau by point samples both ways, edge-manifoldness, components). Curves: true_edges
(samples of the noise-free reference where the true label changes or the visible surface ends)
and curve_metrics. render_mesh draws a mesh coloured by shape with matplotlib (Agg).
"""
import json

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2",
              "int16": "i2", "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4",
              "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4", "double": "f8",
              "float64": "f8"}


def read_ply(path):
    """Binary little-endian or ASCII PLY: {"vertex": {name: array}, "face": {name: array}} with
    face "vertex_indices" an (n, 3) array (triangles only)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header")
    body_start = data.index(b"\n", end) + 1
    fmt, elements = None, []
    for line in data[:end].decode("ascii", "replace").splitlines():
        w = line.split()
        if not w:
            continue
        if w[0] == "format":
            fmt = w[1]
        elif w[0] == "element":
            elements.append((w[1], int(w[2]), []))
        elif w[0] == "property":
            elements[-1][2].append(("list", w[2], w[3], w[4]) if w[1] == "list" else (w[1], w[2]))
    out = {}
    if fmt == "ascii":
        lines = data[body_start:].decode("ascii").split("\n")
        row = 0
        for name, n, props in elements:
            rows = np.array([np.array(l.split(), dtype=float) for l in lines[row:row + n]])
            row += n
            cols, c = {}, 0
            for p in props:
                if p[0] == "list":
                    cols[p[-1]] = rows[:, c + 1:c + 4].astype(np.int64)
                    c += 4
                else:
                    cols[p[-1]] = rows[:, c]
                    c += 1
            out[name] = cols
        return out
    if fmt != "binary_little_endian":
        raise ValueError(f"{path}: {fmt} PLY not supported here")
    pos = body_start
    for name, n, props in elements:
        fields = []
        for p in props:
            if p[0] == "list":
                fields += [(p[-1] + "_count", "<" + _PLY_TYPES[p[1]]),
                           (p[-1], "<" + _PLY_TYPES[p[2]], (3,))]
            else:
                fields.append((p[1], "<" + _PLY_TYPES[p[0]]))
        dt = np.dtype(fields)
        a = np.frombuffer(data, dtype=dt, count=n, offset=pos)
        pos += n * dt.itemsize
        if any(p[0] == "list" for p in props) and n and np.any(a[props[0][-1] + "_count"] != 3):
            raise ValueError(f"{path}: only triangle faces are supported")
        out[name] = {f[0]: a[f[0]] for f in fields if not f[0].endswith("_count")}
    return out


def xyz(ply):
    v = ply["vertex"]
    return np.stack([v["x"], v["y"], v["z"]], 1).astype(np.float64)


# ---------------------------------------------------------------- detection


def score_detection(true_labels, true_types, detected_labels, detected_types, min_true_points):
    """true_labels / detected_labels: per point (-1 = none); *_types: per shape, a type name.
    True shapes with fewer than min_true_points points are left out of recall."""
    true_labels = np.asarray(true_labels)
    detected_labels = np.asarray(detected_labels)
    nt, nd = len(true_types), len(detected_types)
    true_count = np.bincount(true_labels[true_labels >= 0], minlength=nt)[:nt]
    det_count = np.bincount(detected_labels[detected_labels >= 0], minlength=nd)[:nd]
    both = (true_labels >= 0) & (detected_labels >= 0)
    pairs = {}
    if both.any():
        keys = true_labels[both].astype(np.int64) * max(nd, 1) + detected_labels[both]
        k, c = np.unique(keys, return_counts=True)
        pairs = {(int(a // max(nd, 1)), int(a % max(nd, 1))): int(b) for a, b in zip(k, c)}
    candidates = []
    for (t, d), inter in pairs.items():
        iou = inter / (true_count[t] + det_count[d] - inter)
        candidates.append((iou, t, d))
    candidates.sort(key=lambda x: (-x[0], x[1], x[2]))
    matched_t, matched_d, iou_of = {}, {}, {}
    for iou, t, d in candidates:
        if iou < 0.5 or t in matched_t or d in matched_d or true_types[t] != detected_types[d]:
            continue
        matched_t[t], matched_d[d], iou_of[t] = d, t, iou
    evaluated = [t for t in range(nt) if true_count[t] >= max(1, min_true_points)]
    matched = sum(1 for t in evaluated if t in matched_t)
    recall = matched / len(evaluated) if evaluated else 0.0
    precision = len(matched_d) / nd if nd else 0.0
    mean_iou = float(np.mean([iou_of.get(t, 0.0) for t in evaluated])) if evaluated else 0.0
    return {"true_shapes": len(evaluated), "seen_shapes": int((true_count > 0).sum()),
            "detected": nd, "matched": matched, "recall": recall, "precision": precision,
            "mean_iou": mean_iou, "matched_true": {int(t): int(d) for t, d in matched_t.items()},
            "evaluated": evaluated}


# ---------------------------------------------------------------- mesh


def weld(vertices, faces):
    """Merges vertices at exactly the same position; returns (vertices, faces)."""
    unique, inverse = np.unique(vertices, axis=0, return_inverse=True)
    return unique, inverse.reshape(-1)[faces]


def topology(vertices, faces):
    """Edge-manifoldness (no edge in more than two triangles, after welding equal positions),
    the counts of such edges and of boundary edges, and the connected components."""
    if len(faces) == 0:
        return {"edge_manifold": True, "nonmanifold_edges": 0, "boundary_edges": 0,
                "components": 0}
    v, f = weld(vertices, faces)
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    n = len(v)
    g = sparse.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    _, comp = csgraph.connected_components(g, directed=False)
    return {"edge_manifold": bool((counts <= 2).all()),
            "nonmanifold_edges": int((counts > 2).sum()),
            "boundary_edges": int((counts == 1).sum()),
            "components": int(len(np.unique(comp[np.unique(f)])))}


def sample_mesh(vertices, faces, count, rng):
    """`count` points uniform by area on the mesh, the triangle of each, and the mesh's area."""
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    if area.sum() <= 0:
        return np.zeros((0, 3)), np.zeros(0, int), 0.0
    tri = rng.choice(len(faces), size=count, p=area / area.sum())
    r1, r2 = rng.random(count), rng.random(count)
    s = np.sqrt(r1)
    p = (1 - s)[:, None] * a[tri] + (s * (1 - r2))[:, None] * b[tri] + (s * r2)[:, None] * c[tri]
    return p, tri, float(area.sum())


def point_triangle_distance(p, a, b, c):
    """Row-wise exact distance from points p to triangles (a, b, c)."""
    def segment(p, u, v):
        d = v - u
        t = np.clip(((p - u) * d).sum(1) / np.maximum((d * d).sum(1), 1e-300), 0, 1)
        return np.linalg.norm(p - (u + t[:, None] * d), axis=1)
    n = np.cross(b - a, c - a)
    nn = np.linalg.norm(n, axis=1)
    n = n / np.maximum(nn, 1e-300)[:, None]
    h = ((p - a) * n).sum(1)
    q = p - h[:, None] * n
    inside = nn > 0
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= (np.cross(v - u, q - u) * n).sum(1) >= 0
    edges = np.minimum(np.minimum(segment(p, a, b), segment(p, b, c)), segment(p, c, a))
    return np.where(inside, np.abs(h), edges)


def mesh_metrics(vertices, faces, reference, diagonal, taus=(0.005, 0.01), seed=1,
                 max_samples=4_000_000):
    """Accuracy: the fraction of points sampled uniformly on the mesh within tau of the reference
    (nearest reference point); completeness: the fraction of reference points within tau of the
    mesh (the exact distance to the triangle of the nearest mesh sample, the samples about
    tau / 5 apart); F-score their harmonic mean; tau as fractions of the diagonal. Also the mean
    distances both ways, in diagonals."""
    out = {"triangles": int(len(faces)), "vertices": int(len(vertices))}
    out.update(topology(vertices, faces))
    if len(faces) == 0:
        for t in taus:
            out[f"accuracy@{t}"] = out[f"completeness@{t}"] = out[f"f@{t}"] = 0.0
        return out
    rng = np.random.default_rng(seed)
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    area = float(0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum())
    spacing = min(taus) * diagonal / 5
    count = int(np.clip(area / spacing ** 2, 200_000, max_samples))
    points, tri, area = sample_mesh(vertices, faces, count, rng)
    to_reference, _ = cKDTree(reference).query(points, workers=2)
    _, nearest = cKDTree(points).query(reference, workers=2)
    t = tri[nearest]
    to_mesh = point_triangle_distance(reference, a[t], b[t], c[t])
    out["area"] = area
    out["mesh_samples"] = count
    out["accuracy_mean"] = float(to_reference.mean() / diagonal)
    out["completeness_mean"] = float(to_mesh.mean() / diagonal)
    for t in taus:
        acc = float((to_reference <= t * diagonal).mean())
        com = float((to_mesh <= t * diagonal).mean())
        out[f"accuracy@{t}"], out[f"completeness@{t}"] = acc, com
        out[f"f@{t}"] = 2 * acc * com / (acc + com) if acc + com > 0 else 0.0
    return out


# ---------------------------------------------------------------- curves


def true_edges(reference, labels, normals, k=32, max_gap_degrees=120.0, chunk=300_000):
    """Samples of the noise-free reference on the true edges: a reference point is on one when
    one of its k nearest reference neighbours has another true label (an intersection or a
    crease between shapes, or an occlusion boundary in front of another shape), or when its
    same-label neighbours, seen in its tangent plane (the true normal), leave an angular gap wider
    than max_gap_degrees: the visible surface ends there (a hole, an outline, an occlusion, the
    scanner's blind spot). The gap test, unlike a centroid test, holds on the strongly
    anisotropic grids of a scan. Returns the edge points and the reference's median spacing (the
    resolution of these samples)."""
    tree = cKDTree(reference)
    edge = np.zeros(len(reference), bool)
    spacing = []
    for start in range(0, len(reference), chunk):
        q = reference[start:start + chunk]
        lq, nq = labels[start:start + chunk], normals[start:start + chunk]
        d, idx = tree.query(q, k=k + 1, workers=2)
        d, idx = d[:, 1:], idx[:, 1:]
        same = labels[idx] == lq[:, None]
        # A tangent basis per point.
        helper = np.where(np.abs(nq[:, [0]]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
        u = np.cross(nq, helper)
        u /= np.maximum(np.linalg.norm(u, axis=1), 1e-30)[:, None]
        v = np.cross(nq, u)
        off = reference[idx] - q[:, None, :]
        angle = np.arctan2((off * v[:, None, :]).sum(2), (off * u[:, None, :]).sum(2))
        angle = np.sort(np.where(same, angle, np.inf), axis=1)
        count = same.sum(1)
        first = angle[:, 0]
        last = np.take_along_axis(angle, np.maximum(count - 1, 0)[:, None], 1)[:, 0]
        inner = np.diff(np.where(np.isinf(angle), np.nan, angle), axis=1)
        gap = np.maximum(np.nan_to_num(np.nanmax(np.where(np.isnan(inner), -1, inner), axis=1),
                                       nan=0), first + 2 * np.pi - last)
        one_sided = (count < 3) | (gap > np.radians(max_gap_degrees))
        edge[start:start + chunk] = ~same.all(1) | one_sided
        spacing.append(d[:, 0])
    return reference[edge], float(np.median(np.concatenate(spacing)))


def curve_metrics(curves, edge_points, sigma, diagonal, detection):
    """Distances of the optimised curve points to the nearest true-edge sample (p50 / p95 in σ
    and in diagonals), and the fraction of evaluated true shapes whose matched detected shape
    has an outer loop."""
    points = [p for c in curves for p in c["points"]]
    out = {"curve_points": len(points), "loops": len(curves)}
    if points and len(edge_points):
        d, _ = cKDTree(edge_points).query(np.asarray(points), workers=2)
        for q in (50, 95):
            v = float(np.percentile(d, q))
            out[f"p{q}_sigma"] = v / sigma if sigma > 0 else None
            out[f"p{q}_diag"] = v / diagonal
    with_outer = {c["primitive"] for c in curves if c.get("outer")}
    evaluated = detection["evaluated"]
    looped = sum(1 for t in evaluated if detection["matched_true"].get(t, -1) in with_outer)
    out["true_shapes_with_loops"] = looped / len(evaluated) if evaluated else 0.0
    return out


# ---------------------------------------------------------------- pictures

_PALETTE = np.array([[0.90, 0.30, 0.25], [0.25, 0.55, 0.85], [0.35, 0.70, 0.35],
                     [0.95, 0.65, 0.20], [0.60, 0.40, 0.75], [0.30, 0.75, 0.75],
                     [0.85, 0.45, 0.65], [0.65, 0.60, 0.35], [0.45, 0.45, 0.85],
                     [0.80, 0.80, 0.30], [0.50, 0.30, 0.20], [0.20, 0.45, 0.45]])


def render_mesh(path, vertices, faces, shape_ids, title, clip_top=False, max_faces=120_000,
                view=(28, -60)):
    """A PNG of the mesh, each shape its colour, Lambert-shaded, seen from `view` (elevation,
    azimuth in degrees); clip_top drops triangles in the top 15 % of the height (a room's
    ceiling) so that the inside shows."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    fig = plt.figure(figsize=(7, 5.5), dpi=110)
    ax = fig.add_subplot(projection="3d")
    tris = vertices[faces] if len(faces) else np.zeros((0, 3, 3))
    ids = np.asarray(shape_ids) if shape_ids is not None else np.zeros(len(faces), int)
    if len(tris) and clip_top:
        zc = tris[:, :, 2].mean(1)
        lo, hi = vertices[:, 2].min(), vertices[:, 2].max()
        keep = zc < lo + 0.85 * (hi - lo)
        tris, ids = tris[keep], ids[keep]
    if len(tris) > max_faces:
        keep = np.random.default_rng(0).choice(len(tris), max_faces, replace=False)
        tris, ids = tris[keep], ids[keep]
    if len(tris):
        n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
        n /= np.maximum(np.linalg.norm(n, axis=1), 1e-30)[:, None]
        el, az = np.radians(view[0]), np.radians(view[1])
        light = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        shade = 0.35 + 0.65 * np.abs(n @ light)
        colour = _PALETTE[np.mod(ids, len(_PALETTE))] * shade[:, None]
        colour[ids < 0] = 0.6 * shade[ids < 0, None]
        colour = np.clip(colour, 0, 1)
        ax.add_collection3d(Poly3DCollection(tris, facecolors=colour, edgecolors=colour,
                                             linewidths=0.3))
        lo, hi = tris.reshape(-1, 3).min(0), tris.reshape(-1, 3).max(0)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(np.maximum(hi - lo, 1e-3 * (hi - lo).max()), zoom=1.0)
    ax.view_init(*view)
    ax.set_axis_off()
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def load_json(path):
    with open(path) as f:
        return json.load(f)
