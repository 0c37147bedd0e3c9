#!/usr/bin/env python3
"""Open3D peers for scripts/bench, each run as its own process (so /usr/bin/time measures it alone).

  peers_open3d.py poisson INPUT.ply OUTDIR [--depth 9] [--trim 0.05]
      normals by PCA over 30 neighbours, oriented by Open3D's consistent tangent plane propagation
      (15 neighbours), screened Poisson at the given octree depth, then the vertices whose density
      is in the lowest `trim` quantile removed (the usual low-density trim). Writes OUTDIR/mesh.ply
      and OUTDIR/open3d.json (stage times).
  peers_open3d.py planes INPUT.ply OUTDIR --min-points N [--epsilons F,F,...]
      segment_plane used iteratively: the best RANSAC plane (3-point samples, 1000 iterations) of
      the points left, its inliers removed, until a plane has fewer than N inliers; once per
      distance threshold ε (fractions of the bounding-box diagonal). Writes OUTDIR/o3d_planes_<i>.i32
      (per point its plane index, -1 = none) and OUTDIR/open3d.json.
Threads: Open3D's OpenMP loops honour OMP_NUM_THREADS (scripts/bench sets it to 2).
"""
import argparse
import json
import os
import time

import numpy as np
import open3d as o3d


def poisson(args):
    pcd = o3d.io.read_point_cloud(args.input)
    t = {}
    start = time.perf_counter()
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(30))
    t["normals"] = time.perf_counter() - start
    start = time.perf_counter()
    pcd.orient_normals_consistent_tangent_plane(15)
    t["orient"] = time.perf_counter() - start
    start = time.perf_counter()
    mesh, density = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(pcd, depth=args.depth)
    t["poisson"] = time.perf_counter() - start
    start = time.perf_counter()
    density = np.asarray(density)
    mesh.remove_vertices_by_mask(density < np.quantile(density, args.trim))
    t["trim"] = time.perf_counter() - start
    t["total"] = sum(t.values())
    o3d.io.write_triangle_mesh(os.path.join(args.outdir, "mesh.ply"), mesh)
    out = {"method": "open3d_poisson", "depth": args.depth, "trim_quantile": args.trim,
           "points": len(pcd.points), "timings_s": t, "triangles": len(mesh.triangles),
           "vertices": len(mesh.vertices)}
    with open(os.path.join(args.outdir, "open3d.json"), "w") as f:
        json.dump(out, f, indent=1)


def planes(args):
    pcd = o3d.io.read_point_cloud(args.input)
    pts = np.asarray(pcd.points)
    diagonal = float(np.linalg.norm(pts.max(0) - pts.min(0)))
    runs = []
    for i, eps in enumerate(float(e) for e in args.epsilons.split(",")):
        if hasattr(o3d.utility, "random"):
            o3d.utility.random.seed(1)
        start = time.perf_counter()
        labels = np.full(len(pts), -1, np.int32)
        remaining = np.arange(len(pts))
        count = 0
        while len(remaining) >= args.min_points and count < 200:
            sub = pcd.select_by_index(remaining)
            _, inliers = sub.segment_plane(distance_threshold=eps * diagonal, ransac_n=3,
                                           num_iterations=1000)
            if len(inliers) < args.min_points:
                break
            inliers = np.asarray(inliers)
            labels[remaining[inliers]] = count
            remaining = np.delete(remaining, inliers)
            count += 1
        seconds = time.perf_counter() - start
        name = f"o3d_planes_{i}.i32"
        labels.tofile(os.path.join(args.outdir, name))
        runs.append({"method": "o3d_segment_plane", "epsilon_fraction": eps, "seconds": seconds,
                     "types": ["plane"] * count, "labels": name})
    with open(os.path.join(args.outdir, "open3d.json"), "w") as f:
        json.dump({"points": len(pts), "diagonal": diagonal, "min_points": args.min_points,
                   "runs": runs}, f, indent=1)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("mode", choices=["poisson", "planes"])
    p.add_argument("input")
    p.add_argument("outdir")
    p.add_argument("--depth", type=int, default=9)
    p.add_argument("--trim", type=float, default=0.05)
    p.add_argument("--min-points", type=int, default=1000)
    p.add_argument("--epsilons", default="0.0005,0.001,0.002,0.005,0.01,0.02")
    args = p.parse_args()
    os.makedirs(args.outdir, exist_ok=True)
    poisson(args) if args.mode == "poisson" else planes(args)


if __name__ == "__main__":
    main()
