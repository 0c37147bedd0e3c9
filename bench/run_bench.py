#!/usr/bin/env python3
"""The evaluation harness behind scripts/bench: exports the simulated scenes, runs primesh's CLI
and the peers on the same files, scores them and writes bench/results/<case>.json (raw) and the
mesh pictures; bench/report.py turns the results into bench/REPORT.md.

  run_bench.py [--quick] [--only CASE[,CASE...]] [--build build] [--work DIR] [--results DIR]

Every program runs as its own process under /usr/bin/time -v (wall time and peak RSS), on two
threads (primesh --threads 2, CGAL's TBB limited to 2, Open3D's OpenMP OMP_NUM_THREADS=2).
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import evaluate as ev  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PYTHON = "/usr/bin/python3"  # Debian's, which has python3-open3d
TAUS = (0.005, 0.01)


def cases(quick):
    """(case name, export arguments, options). Sizes of the full run are chosen so that it fits
    in about 40 minutes on 2 shared cores (REPORT.md gives the times)."""
    if quick:
        sim = [("room", "--scene=room --points=50000", {}),
               ("facade", "--scene=facade --points=50000", {}),
               ("pipe_rack", "--scene=pipe_rack --points=50000", {})]
        sim += [(f"cad_part_{n}", f"--scene=cad_part --points=30000 --noise={n}", {})
                for n in ("0.005", "0.02")]
        scaling = [50_000, 100_000]
        real = ["pcl/room_scan1.pcd"]
        cad_meshes = [("part", 0.005, 30_000)]
        return sim, scaling, real, cad_meshes, 8
    sim = [("room", "--scene=room --points=600000", {}),
           ("facade", "--scene=facade --points=200000", {}),
           ("pipe_rack", "--scene=pipe_rack --points=200000", {})]
    sim += [(f"cad_part_{n}", f"--scene=cad_part --points=100000 --noise={n}", {})
            for n in ("0.005", "0.01", "0.02", "0.04")]
    # The large scene: no Poisson, no segment_plane loop, no CGAL region growing (each would take
    # many minutes here; REPORT.md says so).
    sim.append(("room_2m", "--scene=room --points=2000000 --density=1",
                {"poisson": False, "o3d_planes": False, "cgal_methods": "ransac"}))
    scaling = [50_000, 100_000, 200_000, 500_000, 1_000_000]  # + room_2m
    real = ["pcl/room_scan1.pcd", "pcl/office1.pcd", "pcl/table_scene_mug_stereo_textured.pcd",
            "cgal/building.ply", "cgal/urban.las"]
    cad_meshes = [(m, n, 100_000) for m in ("part", "fandisk", "anchor") for n in (0.005, 0.02)]
    return sim, scaling, real, cad_meshes, 9


def timed(cmd, log, env=None, timeout=900):
    """Runs cmd under /usr/bin/time -v in its own process group; returns (wall seconds, peak RSS
    MB, return code). A run longer than `timeout` seconds is killed (return code -9)."""
    start = time.perf_counter()
    with open(log, "w") as f:
        proc = subprocess.Popen(["/usr/bin/time", "-v"] + cmd, stdout=f, stderr=subprocess.STDOUT,
                                env=env, start_new_session=True)
        try:
            rc = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, 9)
            proc.wait()
            rc = -9
    wall = time.perf_counter() - start
    text = open(log).read()
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", text)
    return wall, (int(m.group(1)) / 1024 if m else None), rc


def omp_env():
    env = dict(os.environ)
    env["OMP_NUM_THREADS"] = "2"
    return env


def run_primesh(build, cloud, out):
    os.makedirs(out, exist_ok=True)
    wall, rss, rc = timed([f"{build}/bin/primesh", "reconstruct", cloud, "-o", out, "--threads",
                           "2", "--format", "ply", "--quiet"], f"{out}/log.txt")
    res = {"wall_s": wall, "peak_rss_mb": rss, "rc": rc}
    if rc != 0:
        res["error"] = open(f"{out}/log.txt").read()[-2000:]
        return res
    report = ev.load_json(f"{out}/report.json")
    res["report"] = {k: report[k] for k in ("points", "shapes", "curves", "timings_s",
                                            "detection", "mesh")}
    return res


def primesh_detection(out):
    labels = ev.read_ply(f"{out}/labels.ply")["vertex"]["primitive"]
    prims = ev.load_json(f"{out}/primitives.json")["primitives"]
    return labels, [p["type"] for p in prims]


def primesh_mesh(out):
    path = f"{out}/mesh.ply"
    if not os.path.exists(path):
        return np.zeros((0, 3)), np.zeros((0, 3), int), np.zeros(0, int)
    m = ev.read_ply(path)
    return ev.xyz(m), m["face"]["vertex_indices"].astype(np.int64), m["face"]["primitive"]


def best_run(runs, key):
    """The best run of a sweep by recall + precision, ties to the faster."""
    return max(runs, key=lambda r: (r["score"]["recall"] + r["score"]["precision"], -r[key]))


def score_sweep(json_path, true_labels, true_types, nu, time_key="seconds"):
    meta = ev.load_json(json_path)
    d = os.path.dirname(json_path)
    by_method = {}
    for r in meta["runs"]:
        labels = np.fromfile(os.path.join(d, r["labels"]), dtype="<i4")
        r["score"] = ev.score_detection(true_labels, true_types, labels, r["types"], nu)
        by_method.setdefault(r["method"], []).append(r)
    out = {}
    for method, runs in by_method.items():
        best = best_run(runs, time_key)
        out[method] = {"best": best, "sweep": [{k: r[k] for k in ("epsilon_fraction", "seconds")}
                                               | {"recall": r["score"]["recall"],
                                                  "precision": r["score"]["precision"],
                                                  "detected": r["score"]["detected"]}
                                               for r in runs],
                       "normals_s": meta.get("normals_seconds", 0.0)}
    return out


def strip(score):
    return {k: v for k, v in score.items() if k not in ("matched_true", "evaluated")}


def simulated_case(name, export_args, opts, args, poisson_depth):
    work = os.path.join(args.work, name)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    t0 = time.perf_counter()
    subprocess.check_call([f"{args.build}/bin/export_scene", "-o", work] + export_args.split())
    export_s = time.perf_counter() - t0
    scene = ev.load_json(f"{work}/scene.json")
    cloud = f"{work}/cloud.ply"
    true_labels = ev.read_ply(f"{work}/labels.ply")["vertex"]["label"]
    true_types = [s["type"] for s in scene["shapes"]]
    diag, sigma = scene["diagonal"], scene["sigma"]
    result = {"case": name, "kind": "simulated", "scene": {k: v for k, v in scene.items()
                                                          if k != "shapes"},
              "true_shape_types": true_types, "export_s": export_s, "load": os.getloadavg()}
    print(f"[{name}] {scene['points']} points, σ/diag {sigma / diag:.2e}", flush=True)

    ours = run_primesh(args.build, cloud, f"{work}/primesh")
    result["primesh"] = ours
    if ours["rc"] != 0:
        print(f"[{name}] primesh failed: {ours['error'][-300:]}", flush=True)
        return result
    nu = ours["report"]["detection"]["min_support"]
    labels, types = primesh_detection(f"{work}/primesh")
    det = ev.score_detection(true_labels, true_types, labels, types, nu)
    ours["detection"] = strip(det)

    reference_path = f"{work}/reference.ply"
    ref = ev.read_ply(reference_path)
    ref_xyz, ref_labels = ev.xyz(ref), ref["vertex"]["label"]
    v, f, ids = primesh_mesh(f"{work}/primesh")
    ours["mesh_metrics"] = ev.mesh_metrics(v, f, ref_xyz, diag, TAUS)
    ours["curve_metrics"] = score_curves(work, ref, sigma, diag, det)
    picture = os.path.join(args.results, f"{name}_primesh.png")
    ev.render_mesh(picture, v, f, ids, f"primesh: {name} ({len(f)} triangles)",
                   clip_top=name.startswith("room"))
    ours["picture"] = os.path.basename(picture)
    print(f"[{name}] primesh R {det['recall']:.2f} P {det['precision']:.2f} "
          f"F@0.5% {ours['mesh_metrics']['f@0.005']:.3f} "
          f"total {ours['report']['timings_s']['total']:.1f} s", flush=True)

    # Peers on the same cloud.ply, with min_points = primesh's ν.
    # ε at 3, 6 and 12 σ, but not below 0.0005 × diag: below that CGAL's RANSAC finds so few
    # inliers per candidate that it runs for many minutes (seen on the 50k room).
    eps = sorted({round(max(5e-4, k * sigma / diag), 6) for k in (3, 6, 12)})
    eps_arg = ",".join(f"{e:.6g}" for e in eps)
    cdir = f"{work}/cgal"
    os.makedirs(cdir)
    wall, rss, rc = timed([f"{args.build}/bin/cgal_peers", cloud, "-o", cdir,
                           f"--min-points={nu}", f"--epsilons={eps_arg}", "--threads=2",
                           "--methods=" + opts.get("cgal_methods", "ransac,region_growing")],
                          f"{cdir}/log.txt")
    result["cgal"] = {"wall_s": wall, "peak_rss_mb": rss, "rc": rc}
    if rc != 0:
        result["cgal"]["error"] = open(f"{cdir}/log.txt").read()[-600:]
    if os.path.exists(f"{cdir}/cgal.json"):  # the runs done before a failure count
        for method, s in score_sweep(f"{cdir}/cgal.json", true_labels, true_types, nu).items():
            best = s["best"]
            result[method] = {"setting": f"ε {best['epsilon_fraction']:.3g} × diag",
                              "normals_s": s["normals_s"], "detect_s": best["seconds"],
                              "detection": strip(best["score"]), "sweep": s["sweep"]}
    if opts.get("o3d_planes", True):
        odir = f"{work}/o3d_planes"
        wall, rss, rc = timed([PYTHON, f"{ROOT}/bench/peers_open3d.py", "planes", cloud, odir,
                               "--min-points", str(nu), "--epsilons", eps_arg],
                              f"{work}/o3d_planes.log", env=omp_env())
        if rc == 0:
            s = score_sweep(f"{odir}/open3d.json", true_labels, true_types, nu)["o3d_segment_plane"]
            best = s["best"]
            result["o3d_segment_plane"] = {"setting": f"ε {best['epsilon_fraction']:.3g} × diag",
                                           "detect_s": best["seconds"], "wall_s": wall,
                                           "peak_rss_mb": rss, "detection": strip(best["score"]),
                                           "sweep": s["sweep"]}
    if opts.get("poisson", True):
        result["open3d_poisson"] = poisson(args, cloud, f"{work}/poisson", poisson_depth,
                                           ref_xyz, diag, name)
    return result


def score_curves(work, ref, sigma, diag, detection):
    v = ref["vertex"]
    normals = np.stack([v["nx"], v["ny"], v["nz"]], 1).astype(np.float64)
    edges, spacing = ev.true_edges(ev.xyz(ref), v["label"], normals)
    curves = ev.load_json(f"{work}/primesh/curves.json")["curves"]
    out = ev.curve_metrics(curves, edges, sigma, diag, detection)
    out.update({"edge_samples": int(len(edges)), "reference_spacing_diag": spacing / diag})
    return out


def rescore_curves(args):
    """Recomputes the curve metrics of finished simulated cases from their work directories
    (for a change of the true-edge definition without running the programs again)."""
    for path in sorted(os.listdir(args.results)):
        if not path.endswith(".json"):
            continue
        result = ev.load_json(os.path.join(args.results, path))
        work = os.path.join(args.work, result.get("case", ""))
        if result.get("kind") != "simulated" or result["primesh"].get("rc") != 0:
            continue
        scene = ev.load_json(f"{work}/scene.json")
        true_labels = ev.read_ply(f"{work}/labels.ply")["vertex"]["label"]
        labels, types = primesh_detection(f"{work}/primesh")
        det = ev.score_detection(true_labels, [s["type"] for s in scene["shapes"]], labels, types,
                                 result["primesh"]["report"]["detection"]["min_support"])
        result["primesh"]["curve_metrics"] = score_curves(
            work, ev.read_ply(f"{work}/reference.ply"), scene["sigma"], scene["diagonal"], det)
        with open(os.path.join(args.results, path), "w") as f:
            json.dump(result, f, indent=1, default=float)
        print(f"[{result['case']}] curves rescored", flush=True)


def poisson(args, cloud, pdir, depth, ref_xyz, diag, name):
    wall, rss, rc = timed([PYTHON, f"{ROOT}/bench/peers_open3d.py", "poisson", cloud, pdir,
                           "--depth", str(depth)], f"{pdir}.log", env=omp_env())
    res = {"wall_s": wall, "peak_rss_mb": rss, "rc": rc, "depth": depth}
    if rc != 0:
        res["error"] = open(f"{pdir}.log").read()[-1000:]
        return res
    res.update(ev.load_json(f"{pdir}/open3d.json"))
    m = ev.read_ply(f"{pdir}/mesh.ply")
    pv, pf = ev.xyz(m), m["face"]["vertex_indices"].astype(np.int64)
    res["mesh_metrics"] = (ev.mesh_metrics(pv, pf, ref_xyz, diag, TAUS) if ref_xyz is not None
                           else ev.topology(pv, pf) | {"triangles": int(len(pf))})
    if name in ("room", "room_scan1"):
        picture = os.path.join(args.results, f"{name}_poisson.png")
        ev.render_mesh(picture, pv, pf, None, f"Open3D Poisson: {name} ({len(pf)} triangles)",
                       clip_top=name == "room")
        res["picture"] = os.path.basename(picture)
    return res


def real_case(path, args, poisson_depth):
    name = os.path.splitext(os.path.basename(path))[0]
    work = os.path.join(args.work, name)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    # One PLY of the valid points (primesh drops non-finite ones) that every method reads.
    subprocess.check_call([f"{args.build}/bin/primesh", "estimate", path, "-o",
                           f"{work}/estimates.ply", "--quiet", "--threads", "2"])
    e = ev.read_ply(f"{work}/estimates.ply")["vertex"]
    pts = np.stack([e["x"], e["y"], e["z"]], 1).astype("<f4")
    with open(f"{work}/cloud.ply", "wb") as f:
        f.write(f"ply\nformat binary_little_endian 1.0\nelement vertex {len(pts)}\n"
                "property float x\nproperty float y\nproperty float z\nend_header\n".encode())
        f.write(pts.tobytes())
    diag = float(np.linalg.norm(pts.max(0) - pts.min(0)))
    result = {"case": name, "kind": "real", "input": os.path.relpath(path, ROOT),
              "points": int(len(pts)), "diagonal": diag, "load": os.getloadavg()}
    ours = run_primesh(args.build, f"{work}/cloud.ply", f"{work}/primesh")
    result["primesh"] = ours
    if ours["rc"] == 0:
        v, fc, ids = primesh_mesh(f"{work}/primesh")
        ours["topology"] = ev.topology(v, fc)
        # No ground truth: the mesh against the input cloud itself (noise included).
        if len(fc):
            ours["mesh_vs_input"] = ev.mesh_metrics(v, fc, pts.astype(np.float64), diag, TAUS)
        picture = os.path.join(args.results, f"{name}_primesh.png")
        ev.render_mesh(picture, v, fc, ids, f"primesh: {name} ({len(fc)} triangles)")
        ours["picture"] = os.path.basename(picture)
        print(f"[{name}] primesh {ours['report']['shapes']} shapes, {len(fc)} triangles, "
              f"{ours['report']['timings_s']['total']:.1f} s", flush=True)
    if name == "room_scan1":
        result["open3d_poisson"] = poisson(args, f"{work}/cloud.ply", f"{work}/poisson",
                                           poisson_depth, pts.astype(np.float64), diag, name)
    return result


def read_off(path):
    """The vertices and triangles of an OFF mesh (polygons fanned into triangles)."""
    words = [line.split("#")[0].split() for line in open(path)]
    words = [w for w in words if w]
    start = 1 if words[0][0] == "OFF" else 0
    nv, nf = int(words[start][0]), int(words[start][1])
    v = np.array([[float(x) for x in w[:3]] for w in words[start + 1:start + 1 + nv]])
    faces = []
    for w in words[start + 1 + nv:start + 1 + nv + nf]:
        k = [int(x) for x in w[1:1 + int(w[0])]]
        faces += [[k[0], k[i], k[i + 1]] for i in range(1, len(k) - 1)]
    return v, np.array(faces, dtype=np.int64)


def cad_mesh_case(mesh, noise, points, args, poisson_depth):
    """A CAD model of CGAL's demo data (not one of our scenes, so no ground-truth shapes): sampled
    by area, each point moved along its face's normal by Gaussian noise of `noise` × the diagonal
    (as the simulated CAD part); the meshes are scored against the noise-free surface."""
    name = f"{mesh}_{noise}"
    work = os.path.join(args.work, name)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    v, f = read_off(os.path.join(ROOT, "..", "shared", "data", "cgal", f"{mesh}.off"))
    diag = float(np.linalg.norm(v.max(0) - v.min(0)))
    rng = np.random.default_rng(1)
    pts, tri, _ = ev.sample_mesh(v, f, points, rng)
    a, b, c = (v[f[tri, i]] for i in range(3))
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n, axis=1)[:, None]
    pts += n * rng.normal(0.0, noise * diag, points)[:, None]
    reference, _, _ = ev.sample_mesh(v, f, 400_000, rng)
    cloud = f"{work}/cloud.ply"
    with open(cloud, "wb") as out:
        out.write(f"ply\nformat binary_little_endian 1.0\nelement vertex {points}\n"
                  "property float x\nproperty float y\nproperty float z\nend_header\n".encode())
        out.write(pts.astype("<f4").tobytes())
    result = {"case": name, "kind": "cad_mesh", "mesh": f"cgal/{mesh}.off", "noise": noise,
              "points": points, "diagonal": diag, "load": os.getloadavg()}
    ours = run_primesh(args.build, cloud, f"{work}/primesh")
    result["primesh"] = ours
    if ours["rc"] != 0:
        print(f"[{name}] primesh failed: {ours['error'][-300:]}", flush=True)
        return result
    mv, mf, ids = primesh_mesh(f"{work}/primesh")
    ours["mesh_metrics"] = ev.mesh_metrics(mv, mf, reference, diag, TAUS)
    picture = os.path.join(args.results, f"{name}_primesh.png")
    ev.render_mesh(picture, mv, mf, ids, f"primesh: {name} ({len(mf)} triangles)")
    ours["picture"] = os.path.basename(picture)
    result["open3d_poisson"] = poisson(args, cloud, f"{work}/poisson", poisson_depth, reference,
                                       diag, name)
    print(f"[{name}] primesh F@0.5% {ours['mesh_metrics']['f@0.005']:.3f}, Poisson "
          f"{result['open3d_poisson'].get('mesh_metrics', {}).get('f@0.005', 0):.3f}", flush=True)
    return result


def scaling_case(points, args):
    name = f"scaling_{points}"
    work = os.path.join(args.work, name)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    subprocess.check_call([f"{args.build}/bin/export_scene", "-o", work, "--scene=room",
                           f"--points={points}", "--density=0"])
    result = {"case": name, "kind": "scaling", "load": os.getloadavg()}
    result["primesh"] = run_primesh(args.build, f"{work}/cloud.ply", f"{work}/primesh")
    result["points"] = result["primesh"].get("report", {}).get("points", {}).get("read", points)
    cdir = f"{work}/cgal"
    os.makedirs(cdir)
    nu = max(1, result["points"] // 100)
    wall, rss, rc = timed([f"{args.build}/bin/cgal_peers", f"{work}/cloud.ply", "-o", cdir,
                           f"--min-points={nu}", "--epsilons=0.0005", "--threads=2",
                           "--methods=ransac"],
                          f"{cdir}/log.txt")
    if rc == 0:
        meta = ev.load_json(f"{cdir}/cgal.json")
        ransac = [r for r in meta["runs"] if r["method"] == "cgal_ransac"][0]
        result["cgal"] = {"normals_s": meta["normals_seconds"], "ransac_s": ransac["seconds"],
                          "peak_rss_mb": rss}
    print(f"[{name}] {result['primesh'].get('wall_s', 0):.1f} s", flush=True)
    return result


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--quick", action="store_true")
    p.add_argument("--only", default="")
    p.add_argument("--build", default=os.path.join(ROOT, "build"))
    p.add_argument("--work", default="/tmp/primesh-bench")
    p.add_argument("--results", default=os.path.join(ROOT, "bench", "results"))
    p.add_argument("--rescore-curves", action="store_true",
                   help="only recompute the curve metrics of the results from the work directory")
    args = p.parse_args()
    if args.rescore_curves:
        rescore_curves(args)
        return
    os.makedirs(args.work, exist_ok=True)
    os.makedirs(args.results, exist_ok=True)
    only = set(filter(None, args.only.split(",")))
    sim, scaling, real, cad_meshes, depth = cases(args.quick)

    def save(result):
        result["uptime"] = subprocess.check_output(["uptime"]).decode().strip()
        with open(os.path.join(args.results, f"{result['case']}.json"), "w") as f:
            json.dump(result, f, indent=1, default=float)

    started = time.time()
    for name, export_args, opts in sim:
        if not only or name in only:
            save(simulated_case(name, export_args, opts, args, depth))
    for n in scaling:
        if not only or "scaling" in only:
            save(scaling_case(n, args))
    for path in real:
        name = os.path.splitext(os.path.basename(path))[0]
        if not only or name in only:
            save(real_case(os.path.join(ROOT, "..", "shared", "data", path), args, depth))
    for mesh, noise, points in cad_meshes:
        if not only or f"{mesh}_{noise}" in only or "cad_meshes" in only:
            save(cad_mesh_case(mesh, noise, points, args, depth))
    run_path = os.path.join(args.results, "run.json")
    earlier = ev.load_json(run_path) if only and os.path.exists(run_path) else {}
    with open(run_path, "w") as f:
        # A run of some cases (--only) adds its time to the run it completes.
        json.dump({"quick": args.quick,
                   "seconds": earlier.get("seconds", 0.0) + time.time() - started,
                   "finished": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                   "commit": subprocess.check_output(["git", "-C", ROOT, "rev-parse", "--short",
                                                      "HEAD"]).decode().strip(),
                   "lib_commit": subprocess.check_output(["git", "-C", ROOT, "log", "-1",
                                                          "--format=%h", "--", "lib"]
                                                         ).decode().strip(),
                   "dirty": bool(subprocess.check_output(["git", "-C", ROOT, "status",
                                                          "--porcelain", "lib"]).strip()),
                   "nproc": os.cpu_count()}, f, indent=1)


if __name__ == "__main__":
    main()
