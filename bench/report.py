#!/usr/bin/env python3
"""Writes bench/REPORT.md and its plots from bench/results/*.json (run_bench.py's raw results).

  report.py [--results DIR] [--out bench/REPORT.md] [--notes FILE]
--notes appends a hand-written Markdown file (the closing note's prose) to the generated report.
"""
import argparse
import glob
import json
import math
import os

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIM_ORDER = ["room", "facade", "pipe_rack", "cad_part_0.005", "cad_part_0.01", "cad_part_0.02",
             "cad_part_0.04", "room_2m"]
CAD_MESH_ORDER = [f"{m}_{n}" for m in ("part", "fandisk", "anchor") for n in (0.005, 0.02)]
REAL_ORDER = ["room_scan1", "office1", "table_scene_mug_stereo_textured", "building", "urban"]
PEERS = [("cgal_ransac", "CGAL Efficient RANSAC"), ("cgal_region_growing", "CGAL region growing"),
         ("o3d_segment_plane", "Open3D segment_plane ×N")]
TARGET_RECALL, TARGET_PRECISION, TARGET_F = 0.95, 0.9, 0.95


def fmt(v, d=2):
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "**no**"
    if isinstance(v, float):
        return f"{v:.{d}f}"
    return str(v)


def bold_if(text, cond):
    return f"**{text}**" if cond else text


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def load(results):
    data = {}
    for path in glob.glob(os.path.join(results, "*.json")):
        with open(path) as f:
            data[os.path.splitext(os.path.basename(path))[0]] = json.load(f)
    return data


def ok(r):
    return r is not None and r.get("primesh", {}).get("rc") == 0


def runs(data, names=SIM_ORDER):
    """(name, result, primesh's result) of the cases in `names` where primesh ran."""
    for name in names:
        r = data.get(name)
        if ok(r):
            yield name, r, r["primesh"]


def headline(data):
    rows = []
    for name, r, p in runs(data):
        d, m, t = p["detection"], p["mesh_metrics"], p["report"]["timings_s"]
        poisson = r.get("open3d_poisson", {}).get("mesh_metrics", {}).get("triangles")
        share = f"{100 * m['triangles'] / poisson:.1f} %" if poisson else "—"
        rows.append([name, r["scene"]["points"],
                     bold_if(fmt(d["recall"]), d["recall"] < TARGET_RECALL),
                     bold_if(fmt(d["precision"]), d["precision"] < TARGET_PRECISION),
                     fmt(d["mean_iou"]),
                     bold_if(fmt(m["f@0.005"], 3), m["f@0.005"] < TARGET_F), fmt(m["f@0.01"], 3),
                     fmt(m["edge_manifold"]), m["components"],
                     p["report"]["mesh"]["checks"].get("crack_edges", "—"), m["triangles"], share,
                     fmt(t["total"], 1), fmt(p["peak_rss_mb"], 0)])
    return table(["scene", "points", "recall", "precision", "mean IoU", "F@0.5 %", "F@1 %",
                  "edge-manifold", "components", "crack edges (report.json)", "triangles",
                  "of Poisson's", "total s", "peak RSS MB"], rows)


def detection_table(data):
    rows = []
    for name, r, p in runs(data):
        t = p["report"]["timings_s"]
        nu = p["report"]["detection"]["min_support"]

        def row(method, setting, d, normals, detect):
            return [name, method, setting, nu, f"{d['true_shapes']} / {d['seen_shapes']}",
                    d["detected"], d["matched"], fmt(d["recall"]), fmt(d["precision"]),
                    fmt(d["mean_iou"]), fmt(normals, 1), fmt(detect, 1)]
        rows.append(row("primesh", "defaults", p["detection"], t["estimate"], t["detect"]))
        for key, label in PEERS:
            if key in r:
                q = r[key]
                rows.append(row(label, q["setting"], q["detection"], q.get("normals_s"),
                                q["detect_s"]))
    return table(["scene", "method", "setting", "ν", "true shapes (≥ ν / seen)", "detected",
                  "matched", "recall", "precision", "mean IoU", "normals s", "detect s"], rows)


def mesh_table(data, names=SIM_ORDER + ["room_scan1"]):
    rows = []
    for name, r, p in runs(data, names):
        real = r["kind"] == "real"
        m = p.get("mesh_vs_input", p.get("topology")) if real else p["mesh_metrics"]
        if m is None:
            continue
        label = name + (" (vs input)" if real else "")

        def row(method, m, seconds, rss, note=""):
            return [label, method, fmt(m.get("f@0.005"), 3), fmt(m.get("f@0.01"), 3),
                    fmt(m.get("accuracy@0.005"), 3), fmt(m.get("completeness@0.005"), 3),
                    fmt(m["edge_manifold"]), m["nonmanifold_edges"], m["components"],
                    m["triangles"], fmt(seconds, 1), fmt(rss, 0) + note]
        rows.append(row("primesh", m, p["report"]["timings_s"]["total"], p["peak_rss_mb"]))
        q = r.get("open3d_poisson")
        if q and q.get("rc") == 0:
            rows.append(row(f"Open3D Poisson (depth {q['depth']})", q["mesh_metrics"],
                            q["timings_s"]["total"], q["peak_rss_mb"]))
    return table(["scene", "method", "F@0.5 %", "F@1 %", "accuracy@0.5 %", "completeness@0.5 %",
                  "edge-manifold", "non-manifold edges", "components", "triangles", "time s",
                  "peak RSS MB"], rows)


def curves_table(data):
    rows = []
    for name, r, p in runs(data):
        c = p["curve_metrics"]
        rows.append([name, c["loops"], c["curve_points"], c["edge_samples"],
                     fmt(c.get("p50_sigma"), 1), fmt(c.get("p95_sigma"), 1),
                     f"{c.get('p50_diag', 0):.2e}", f"{c.get('p95_diag', 0):.2e}",
                     f"{c['reference_spacing_diag']:.1e}", fmt(c["true_shapes_with_loops"])])
    return table(["scene", "loops", "curve points", "true-edge samples", "p50 / σ", "p95 / σ",
                  "p50 / diag", "p95 / diag", "reference spacing / diag",
                  "true shapes with loops"], rows)


def stages_table(data):
    rows = []
    for name, r, p in runs(data, SIM_ORDER + REAL_ORDER):
        t = p["report"]["timings_s"]
        rows.append([name, p["report"]["points"]["read"]] +
                    [fmt(t.get(s), 2) for s in ("estimate", "detect", "boundary", "optimize",
                                                "mesh", "total")] +
                    [fmt(p["wall_s"], 1), fmt(p["peak_rss_mb"], 0),
                     f"{r['load'][0]:.1f}"])
    return table(["case", "points", "estimate s", "detect s", "boundary s", "optimize s",
                  "mesh s", "total s", "process wall s", "peak RSS MB", "load (1 min)"], rows)


def scaling_points(data):
    pts = []
    for name, r in data.items():
        if (r.get("kind") == "scaling" or name == "room_2m") and ok(r):
            p = r["primesh"]
            n = p["report"]["points"]["read"]
            pts.append((n, p["report"]["timings_s"]["total"], p["peak_rss_mb"],
                        p["report"]["timings_s"]["estimate"] + p["report"]["timings_s"]["detect"],
                        r.get("cgal", {}), name, r["load"][0]))
    return sorted(pts)


def exponent(x, y):
    if len(x) < 2:
        return None
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def scaling_table(data):
    pts = scaling_points(data)
    rows = []
    for n, total, rss, ed, cgal, name, load in pts:
        cg = (cgal.get("normals_s", 0) + cgal.get("ransac_s", 0)) if cgal.get("ransac_s") else None
        rows.append([n, fmt(total, 1), fmt(ed, 1), fmt(cg, 1), fmt(rss, 0),
                     f"{rss * 1e6 / n:.0f}" if rss else "—", f"{load:.1f}"])
    text = table(["points", "whole pipeline s", "estimate + detect s",
                  "CGAL PCA normals + RANSAC (ε 0.0005 × diag) s", "peak RSS MB", "bytes / point",
                  "load (1 min)"], rows)
    if len(pts) >= 2:
        n = [p[0] for p in pts]
        text += (f"\nFitted exponents (least squares on log–log, time ∝ n^a): whole pipeline "
                 f"a = {exponent(n, [p[1] for p in pts]):.2f}, estimate + detect "
                 f"a = {exponent(n, [p[3] for p in pts]):.2f}, peak RSS "
                 f"a = {exponent(n, [p[2] for p in pts]):.2f}.\n")
    return text


def real_table(data):
    rows = []
    for name in REAL_ORDER:
        r = data.get(name)
        if not ok(r):
            if r:
                rows.append([name, r.get("points"), "failed", "", "", "", "", "", "", "", ""])
            continue
        p = r["primesh"]
        rep, top = p["report"], p["topology"]
        checks = rep["mesh"]["checks"]
        rows.append([name, rep["points"]["read"], rep["points"]["outliers"], rep["shapes"],
                     rep["curves"], top["triangles"] if "triangles" in top else
                     rep["mesh"]["triangles"], fmt(top["edge_manifold"]), top["components"],
                     checks.get("crack_edges", "—"), fmt(rep["timings_s"]["total"], 1),
                     fmt(p["peak_rss_mb"], 0)])
    return table(["scan", "points", "outliers", "shapes", "loops", "triangles", "edge-manifold",
                  "components", "crack edges (report.json)", "total s", "peak RSS MB"], rows)


def plots(data, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    made = []
    noise = [("0.005", 0.5), ("0.01", 1), ("0.02", 2), ("0.04", 4)]
    cad = [(pct, data.get(f"cad_part_{n}")) for n, pct in noise if ok(data.get(f"cad_part_{n}"))]
    if cad:
        fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
        x = [c[0] for c in cad]
        for key, label in [("primesh", "primesh")] + PEERS:
            rec = [r[key]["detection"]["recall"] if key in r else np.nan for _, r in cad]
            pre = [r[key]["detection"]["precision"] if key in r else np.nan for _, r in cad]
            axes[0].plot(x, rec, "o-", label=label)
            axes[1].plot(x, pre, "o-", label=label)
        for key, label in [("primesh", "primesh"), ("open3d_poisson", "Open3D Poisson")]:
            f = [r[key]["mesh_metrics"]["f@0.005"] if r.get(key, {}).get("mesh_metrics") else
                 np.nan for _, r in cad]
            axes[2].plot(x, f, "o-", label=label)
        for ax, t in zip(axes, ["primitive recall", "primitive precision", "mesh F-score @ τ 0.5 %"]):
            ax.set_xlabel("noise σ, % of the diagonal")
            ax.set_title(f"CAD part: {t}")
            ax.set_ylim(-0.03, 1.03)
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=7)
        axes[2].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "quality_vs_noise.png"), dpi=100)
        plt.close(fig)
        made.append("quality_vs_noise.png")
    pts = scaling_points(data)
    if len(pts) >= 2:
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
        n = np.array([p[0] for p in pts])
        axes[0].loglog(n, [p[1] for p in pts], "o-", label="primesh whole pipeline")
        axes[0].loglog(n, [p[3] for p in pts], "s--", label="primesh estimate + detect")
        cg = [(p[0], p[4]["normals_s"] + p[4]["ransac_s"]) for p in pts if p[4].get("ransac_s")]
        if cg:
            axes[0].loglog([c[0] for c in cg], [c[1] for c in cg], "^:",
                           label="CGAL PCA normals + RANSAC")
        axes[0].set_xlabel("points (room scene)")
        axes[0].set_ylabel("seconds (2 threads)")
        axes[0].legend(fontsize=8)
        axes[0].grid(alpha=0.3, which="both")
        axes[1].loglog(n, [p[2] for p in pts], "o-")
        axes[1].set_xlabel("points (room scene)")
        axes[1].set_ylabel("peak RSS, MB")
        axes[1].grid(alpha=0.3, which="both")
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "time_vs_points.png"), dpi=100)
        plt.close(fig)
        made.append("time_vs_points.png")
    return made


def shortfalls(data):
    notes = []
    for name in SIM_ORDER:
        r = data.get(name)
        if not ok(r):
            if r:
                notes.append(f"* {name}: primesh failed.")
            continue
        p = r["primesh"]
        d, m = p["detection"], p["mesh_metrics"]
        misses = []
        if d["recall"] < TARGET_RECALL:
            misses.append(f"recall {d['recall']:.2f} < 0.95")
        if d["precision"] < TARGET_PRECISION:
            misses.append(f"precision {d['precision']:.2f} < 0.9")
        if m["f@0.005"] < TARGET_F:
            misses.append(f"F@0.5 % {m['f@0.005']:.3f} < 0.95")
        if not m["edge_manifold"]:
            misses.append(f"not edge-manifold ({m['nonmanifold_edges']} edges)")
        poisson = r.get("open3d_poisson", {}).get("mesh_metrics", {}).get("triangles")
        if poisson and m["triangles"] > 0.05 * poisson:
            misses.append(f"{100 * m['triangles'] / poisson:.1f} % of Poisson's triangles > 5 %")
        if misses:
            notes.append(f"* {name}: " + "; ".join(misses) + ".")
    room = data.get("room")
    if ok(room):
        t = room["primesh"]["report"]["timings_s"]
        ed = t["estimate"] + t["detect"]
        c = room.get("cgal_ransac")
        if c:
            cg = c["normals_s"] + c["detect_s"]
            notes.append(f"* room {room['scene']['points']}: estimate + detect {ed:.1f} s "
                         f"against CGAL PCA normals + RANSAC {cg:.1f} s (best ε; CGAL without "
                         f"MST orientation) — {'met' if ed <= cg else '**not met**'}.")
        notes.append(f"* room {room['scene']['points']}: whole reconstruction {t['total']:.1f} s "
                     f"(target ≤ 10 s) — {'met' if t['total'] <= 10 else '**not met**'}"
                     + (f"; Open3D Poisson {room['open3d_poisson']['timings_s']['total']:.0f} s."
                        if room.get("open3d_poisson", {}).get("rc") == 0 else "."))
    return "\n".join(notes) + "\n"


def targets_table(data):
    """The targets of issues 3, 4 and 5 against this run, one row each."""
    sims = list(runs(data))
    if not sims:
        return ""

    def per_scene(value, good):
        parts = [f"{name} {value(p)}" for name, _, p in sims]
        met = all(good(p) for _, _, p in sims)
        return "; ".join(parts), "met" if met else "**not met**"
    rows = []
    text, verdict = per_scene(
        lambda p: f"{p['detection']['recall']:.2f} / {p['detection']['precision']:.2f}",
        lambda p: p["detection"]["recall"] >= TARGET_RECALL
        and p["detection"]["precision"] >= TARGET_PRECISION)
    rows.append(["detection recall ≥ 0.95 / precision ≥ 0.9 on every scene (3)", text, verdict])
    room = data.get("room")
    if ok(room) and "cgal_ransac" in room:
        t, c = room["primesh"]["report"]["timings_s"], room["cgal_ransac"]
        ed, cg = t["estimate"] + t["detect"], c["normals_s"] + c["detect_s"]
        rows.append(["estimate + detect of the 600k room ≤ CGAL normals + RANSAC (3)",
                     f"{t['estimate']:.1f} + {t['detect']:.1f} = {ed:.1f} s against CGAL PCA "
                     f"normals {c['normals_s']:.1f} s + RANSAC {c['detect_s']:.1f} s = {cg:.1f} s "
                     f"(unoriented)", "met" if ed <= cg else "**not met**"])
    text, verdict = per_scene(lambda p: f"{p['mesh_metrics']['f@0.005']:.3f}",
                              lambda p: p["mesh_metrics"]["f@0.005"] >= TARGET_F)
    rows.append(["mesh F ≥ 0.95 at τ = 0.5 % on every scene (5)", text, verdict])
    text, verdict = per_scene(
        lambda p: "yes" if p["mesh_metrics"]["edge_manifold"] else
        f"no ({p['mesh_metrics']['nonmanifold_edges']})", lambda p: p["mesh_metrics"]["edge_manifold"])
    rows.append(["edge-manifold (5; non-manifold edges after welding)", text, verdict])
    shares = [p["mesh_metrics"]["triangles"] / r["open3d_poisson"]["mesh_metrics"]["triangles"]
              for _, r, p in sims if r.get("open3d_poisson", {}).get("mesh_metrics")]
    if shares:
        rows.append(["≤ 5 % of Poisson's triangles (5)",
                     f"{100 * min(shares):.1f}–{100 * max(shares):.1f} %",
                     "met" if max(shares) <= 0.05 else "**not met**"])
    if ok(room):
        t = room["primesh"]["report"]["timings_s"]
        q = room.get("open3d_poisson", {})
        rows.append(["whole reconstruction of the 600k room ≤ 10 s on 2 cores (5)",
                     f"{t['total']:.1f} s at load {room['load'][0]:.1f} (estimate {t['estimate']:.1f}, "
                     f"detect {t['detect']:.1f}, boundary {t['boundary']:.1f}, optimize "
                     f"{t['optimize']:.1f}, mesh {t['mesh']:.2f} s)"
                     + (f"; Open3D Poisson {q['timings_s']['total']:.0f} s" if q.get("rc") == 0
                        else ""), "met" if t["total"] <= 10 else "**not met**"])
    curves = [(name, p["curve_metrics"]) for name, _, p in sims]
    text = "; ".join(f"{name} p50 {c.get('p50_sigma', 0):.1f} σ, p95 {c.get('p95_sigma', 0):.1f} σ "
                     f"(reference spacing {c['reference_spacing_diag'] * r['scene']['diagonal'] / r['scene']['sigma']:.1f} σ), "
                     f"loops on {c['true_shapes_with_loops']:.2f} of the true shapes"
                     for (name, c), (_, r, _) in zip(curves, sims))
    rows.append(["boundary curves: distance to the true edges, shapes with loops (4)", text,
                 "see the curve table"])
    return table(["target (issue)", "this run", ""], rows)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--results", default=os.path.join(ROOT, "bench", "results"))
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "REPORT.md"))
    p.add_argument("--notes", default="")
    args = p.parse_args()
    data = load(args.results)
    run = data.pop("run", {})
    made = plots(data, args.results)
    rel = os.path.relpath(args.results, os.path.dirname(args.out))
    loads = [r["load"][0] for r in data.values() if "load" in r]
    md = [f"# primesh benchmark report (`scripts/bench{' --quick' if run.get('quick') else ''}`)\n\n",
          f"Run finished {run.get('finished', '?')}: harness at commit `{run.get('commit', '?')}`, "
          f"library (`lib/`) at `{run.get('lib_commit', '?')}`"
          f"{' with uncommitted changes' if run.get('dirty') else ''}; "
          f"{run.get('nproc', '?')} cores, {run.get('seconds', 0) / 60:.0f} min. Every method runs "
          f"as its own process on 2 threads where it can use them. The machine was shared with other work: the 1-minute "
          f"load average was {min(loads, default=0):.1f}–{max(loads, default=0):.1f} during the "
          f"cases (column \"load\" below), so timings are indicative (±50 %). Raw results: "
          f"`{rel}/*.json`.\n\n"]
    md.append(open(os.path.join(ROOT, "bench", "report_methods.md")).read())
    md.append("\n## Headline (primesh)\n\nBold: short of the targets of issues 3 and 5 (recall "
              "≥ 0.95, precision ≥ 0.9, F ≥ 0.95 at τ = 0.5 % of the diagonal).\n\n")
    md.append(headline(data))
    md.append("\n## Primitive detection against the peers\n\n")
    md.append(detection_table(data))
    md.append("\n## Mesh against Open3D Poisson (issue 5)\n\n")
    md.append(mesh_table(data))
    md.append("\n## CGAL's CAD models, sampled (issue 5)\n\nThree CAD meshes of CGAL's demo data "
              "(`../shared/data/cgal/`), not made by us: sampled by area (100k points; 30k with "
              "--quick), each moved along its face's normal by Gaussian noise of 0.5 % or 2 % of "
              "the diagonal; "
              "both meshes are scored against the noise-free model. No ground-truth shapes, so "
              "no detection scores.\n\n")
    md.append(mesh_table(data, CAD_MESH_ORDER))
    md.append("\n## Boundary curves (issue 4)\n\n")
    md.append(curves_table(data))
    md.append("\n## Time per stage and peak memory (primesh)\n\n")
    md.append(stages_table(data))
    md.append("\n## Scaling (room scene)\n\n")
    md.append(scaling_table(data))
    md.append("\n## Real scans (no ground truth)\n\n")
    md.append(real_table(data))
    md.append("\n## Plots and pictures\n\n")
    for m in made:
        md.append(f"![{m}]({rel}/{m})\n\n")
    for name in SIM_ORDER + CAD_MESH_ORDER + REAL_ORDER:
        r = data.get(name)
        for key in ("primesh", "open3d_poisson"):
            pic = (r or {}).get(key, {}).get("picture")
            if pic:
                md.append(f"![{name} {key}]({rel}/{pic})\n")
    md.append("\n## Closing note: the targets of the other issues\n\n")
    md.append(targets_table(data))
    md.append("\nPer scene, what falls short:\n\n")
    md.append(shortfalls(data))
    if args.notes:
        md.append("\n" + open(args.notes).read())
    with open(args.out, "w") as f:
        f.write("".join(md))


if __name__ == "__main__":
    main()
