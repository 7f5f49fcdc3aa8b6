#!/usr/bin/env python3
"""The grid's bill from tools/bench-grid's measurements (WORK/measurements.tsv).

Reads the tab-separated records bench-grid wrote (one stage run each: its
frames, descriptors, CPU = user + system seconds, wall seconds) and prints, as
Markdown, the measured per-frame costs and what the declared grid costs for
ViDRILO's Sequences 1 + 2: CPU hours per cell and in total (bounded and exact
mode), wall time on this machine, on one 16-core node and through SHARDS on a
cluster. Every figure it prints is a measurement or arithmetic on
measurements; the scaling rules are printed with it. Only the standard library.
"""
import argparse
import math
import sys
from collections import defaultdict

SEQ1, SEQ2 = 2389, 4579  # ViDRILO Sequence 1 (training) and Sequence 2 (test)
NFRAMES = SEQ1 + SEQ2


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("measurements", nargs="+", help="measurements.tsv of bench-grid runs (a later file's record "
                    "of the same measurement replaces an earlier one's)")
    ap.add_argument("--repo", default="")
    ap.add_argument("--date", default="")
    ap.add_argument("--host", default="")
    ap.add_argument("--commit", default="")
    a = ap.parse_args()
    rows = [l.rstrip("\n").split("\t") for f in a.measurements for l in open(f) if l.strip()]
    meta, grid, exact_args = {}, {}, {}
    det_m, desc_m, clu_m, enc_m, mrg_m = {}, {}, {}, {}, {}
    train_m = defaultdict(dict)
    cls_m, smooth_m, score_m = {}, {}, {}
    train_gaps = set()
    for r in rows:
        k = r[0]
        if k == "meta":
            if r[1] == "grid" or r[1] == "cluster":
                grid[r[2]] = r[3].split() if len(r) > 3 else []
            elif r[1] == "exact_args":
                exact_args[r[2]] = r[3] if len(r) > 3 else ""
            else:  # several runs: their values joined
                v = r[2] if len(r) > 2 else ""
                meta[r[1]] = v if meta.get(r[1], v) == v else meta[r[1]] + " / " + v
        elif k == "detect":  # src det mode threads frames cpu wall kp
            det_m[(r[1], r[2], int(r[4]))] = dict(frames=int(r[5]), cpu=float(r[6]), wall=float(r[7]),
                                                  kp=int(r[8] or 0))
        elif k == "describe":  # src det feat mode threads frames cpu wall n dim timedout
            desc_m[(r[1], r[2], r[3], r[4], int(r[5]))] = dict(
                frames=int(r[6]), cpu=float(r[7]), wall=float(r[8]), n=int(r[9] or 0), dim=int(r[10] or 0),
                timedout=r[11] == "1")
        elif k == "cluster":  # feat k threads samples cpu wall status
            clu_m[(r[1], int(r[2]), int(r[3]))] = dict(n=int(r[4]), cpu=float(r[5]), wall=float(r[6]), gap=r[7] == "gap")
        elif k == "encode":  # feat k threads n cpu wall
            enc_m[(r[1], int(r[2]), int(r[3]))] = dict(n=int(r[4]), cpu=float(r[5]), wall=float(r[6]))
        elif k == "merge":  # feat shards n cpu wall same
            mrg_m[r[1]] = dict(n=int(r[3]), cpu=float(r[4]), wall=float(r[5]), same=r[6])
        elif k == "train":  # cls k frames threads cpu wall
            train_m[(r[1], int(r[2]))][(int(r[3]), int(r[4]))] = dict(cpu=float(r[5]), wall=float(r[6]))
        elif k == "classify":  # cls k frames threads cpu wall
            cls_m[(r[1], int(r[2]), int(r[4]))] = dict(frames=int(r[3]), cpu=float(r[5]), wall=float(r[6]))
        elif k == "smooth":  # method cls k frames cpu wall
            smooth_m[(r[1], r[2], int(r[3]))] = dict(frames=int(r[4]), cpu=float(r[5]), wall=float(r[6]))
        elif k == "score":  # cls k frames cpu wall
            score_m[(r[1], int(r[2]))] = dict(frames=int(r[3]), cpu=float(r[4]), wall=float(r[5]))
        elif k == "train-gap":
            train_gaps.add(int(r[1]))

    dets, feats = grid.get("dets", []), grid.get("feats", [])
    dicts = [int(x) for x in grid.get("dicts", [])]
    clss, glob = grid.get("classifiers", []), grid.get("global", [])
    smooth_none = (grid.get("smooth_none") or ["none"])[0]
    smooths = [s for s in grid.get("smooth", []) if s != smooth_none]
    n_smooth_cells = 1 + len(smooths)  # the unsmoothed report and one per method
    nodes = [int(x) for x in grid.get("nodes", ["1"])]
    shards = int((grid.get("shards") or ["16"])[0])
    node_cores = int((grid.get("node_cores") or ["16"])[0])
    max_samples = int(meta.get("max_samples", "100000"))
    ncores = int(meta.get("nproc", "2"))
    sources = [s for s in ("real", "synth") if any(k[0] == s for k in det_m)]

    out = []
    p = out.append

    def f2(x):
        return "–" if x is None else f"{x:.2f}"

    def hours(x):
        return "–" if x is None else f"{x / 3600:.2f}"

    def ratio(a, b):
        return a / b if b > 0 else 1.0

    # 1 -> 2 thread scaling of a pair of measurements, capped at the cores here
    def scale(m1, m2):
        if not m1 or not m2 or m2["wall"] <= 0:
            return 1.0
        return max(1.0, min(float(ncores), m1["wall"] / m2["wall"])) if ncores >= 2 else 1.0

    p("# The grid's bill (tools/bench-grid)")
    p("")
    p(f"- Date: {a.date}; host {a.host}, {ncores} cores; load average at start {meta.get('load_start', '?')}, "
      f"at the end {meta.get('load_end', '?')}. Repository commit {a.commit}.")
    p(f"- The declared grid (bin/semloc-pipeline json, GRID_* defaults): detectors {' '.join(dets)}; local features "
      f"{' '.join(feats)}; K {' '.join(map(str, dicts))}; classifiers {' '.join(clss)}; smoothing {smooth_none} "
      f"{' '.join(smooths)}; global features {' '.join(glob) or '–'}; encodings {' '.join(grid.get('encodings', []))}, "
      f"pyramids {' '.join(grid.get('pyramids', []))} (only bow without pyramid is priced).")
    ncells = len(dets) * len(feats) * len(dicts) * len(clss) * n_smooth_cells + len(glob) * len(clss) * n_smooth_cells
    p(f"- Reports of the grid: {len(dets)} x {len(feats)} x {len(dicts)} x {len(clss)} x {n_smooth_cells} local + "
      f"{len(glob)} x {len(clss)} x {n_smooth_cells} global = {ncells}.")
    p(f"- ViDRILO Sequences 1 + 2: {SEQ1:,} + {SEQ2:,} = {NFRAMES:,} frames of 640x480; detect, describe and encode "
      f"run on both, cluster and train on Sequence 1, classify, smooth and score on Sequence 2.")
    p("- CPU = user + system seconds of the whole process (/usr/bin/time), so it includes start-up, reading and "
      "writing: per-frame figures from few frames are upper bounds. Wall times on a loaded machine are noisy; the 1 -> 2 "
      "thread speed-ups are measured in the same run.")
    p("")

    # ------------------------------------------------------------------ per frame
    def per_frame(src, det, feat, mode):
        """CPU s per frame at 1 thread and whether it is a lower bound. Exact mode, measured on the first frames
        only: bounded mode's per-frame CPU x (exact / bounded on those frames) when bounded mode was run there
        too (bounded-sub), else exact mode's own CPU per frame"""
        m = desc_m.get((src, det, feat, mode, 1))
        if m is None and mode == "exact" and not exact_args.get(feat, ""):
            m = desc_m.get((src, det, feat, "bounded", 1))  # no exact options: exact mode is bounded mode
            mode = "bounded"
        if m is None or m["frames"] <= 0:
            return None, False
        sub = desc_m.get((src, det, feat, "bounded-sub", 1))
        full = desc_m.get((src, det, feat, "bounded", 1))
        if mode == "exact" and sub and full and sub["cpu"] > 0:
            return full["cpu"] / full["frames"] * m["cpu"] / sub["cpu"], m["timedout"]
        return m["cpu"] / m["frames"], m["timedout"]

    def exact_ratio(src, det, feat):
        """exact CPU / bounded CPU on the same frames (None when not measured)"""
        m, sub = desc_m.get((src, det, feat, "exact", 1)), desc_m.get((src, det, feat, "bounded-sub", 1))
        return m["cpu"] / sub["cpu"] if m and sub and sub["cpu"] > 0 else None

    p("## Measured per frame (640x480, CPU s at 1 thread; speed-up = wall at 1 thread / wall at 2 threads)")
    p("")
    for src in sources:
        nf = next((v["frames"] for k, v in det_m.items() if k[0] == src), 0)
        what = ("real Kinect frames (tests/data/kinect)" if src == "real"
                else f"synthetic frames (bin/synth {meta.get('synth_opts', '')})")
        ne = next((v["frames"] for k, v in desc_m.items() if k[0] == src and k[3] == "exact"), None)
        p(f"### {what}: {nf} frame(s) bounded" + (f", {ne} in exact mode" if ne else ""))
        p("")
        p("| detector | feature | keypoints per frame | descriptors per frame | dim | bounded CPU s per frame | "
          "speed-up 1->2 | exact CPU s per frame | exact / bounded |")
        p("|---|---|---:|---:|---:|---:|---:|---:|---:|")
        for det in dets:
            d1, d2 = det_m.get((src, det, 1)), det_m.get((src, det, 2))
            if d1:
                p(f"| {det} | (detect) | {d1['kp'] / d1['frames']:.0f} | | | {d1['cpu'] / d1['frames']:.3f} | "
                  f"{scale(d1, d2):.2f}x | | |")
            for feat in feats:
                b1 = desc_m.get((src, det, feat, "bounded", 1))
                b2 = desc_m.get((src, det, feat, "bounded", 2))
                if not b1:
                    continue
                e, to = per_frame(src, det, feat, "exact")
                eb = b1["cpu"] / b1["frames"]
                ex = "–" if e is None else (">= " if to else "") + f"{e:.3f}" + \
                    ("" if exact_args.get(feat, "") else " (= bounded)")
                er = exact_ratio(src, det, feat)
                er = ratio(e, eb) if er is None and e is not None else er
                p(f"| {det} | {feat} | | {b1['n'] / b1['frames']:.0f} | {b1['dim']} | {eb:.3f} | {scale(b1, b2):.2f}x | "
                  f"{ex} | {'–' if er is None else ('>= ' if to else '') + f'{er:.1f}x'} |")
        for g in glob:
            b1, b2 = desc_m.get((src, "-", g, "bounded", 1)), desc_m.get((src, "-", g, "bounded", 2))
            if b1:
                p(f"| (whole frame) | {g} | | 1 | {b1['dim']} | {b1['cpu'] / b1['frames']:.3f} | {scale(b1, b2):.2f}x | "
                  f"(= bounded) | |")
        p("")
    if any(k[3] == "bounded-sub" for k in desc_m):
        p("Exact mode is measured on the first frame(s) only, bounded mode too on the same frames; exact CPU per frame "
          "= bounded CPU per frame over all the frames x (exact / bounded on those frames), the last column.")
    p("Exact mode: " + "; ".join(f"{f}: `{exact_args[f]}`" if exact_args[f] else f"{f}: none (exact = bounded)"
                                 for f in feats + glob if f in exact_args) + ".")
    if any(v["timedout"] for v in desc_m.values()):
        p("A `>=` figure is a run stopped at --exact-timeout: its CPU until then, a lower bound.")
    p("")

    # ------------------------------------------------------------------ later stages
    p("## Measured later stages")
    p("")
    p("Cluster and encode: the bounded descriptors of the real frames (of the grid detector with the most of them), "
      "1 and 2 threads. The paper's cluster draws min(max_samples = "
      f"{max_samples:,}, descriptors of Sequence 1) descriptors; its cost is scaled linearly in the number of "
      "descriptors clustered, encode's in the number encoded.")
    p("")
    p("| feature | K | descriptors clustered | cluster CPU s | per 1000 descriptors | speed-up 1->2 | encode CPU s | "
      "µs per descriptor | speed-up 1->2 |")
    p("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for feat in feats:
        for k in dicts:
            c1, c2 = clu_m.get((feat, k, 1)), clu_m.get((feat, k, 2))
            e1, e2 = enc_m.get((feat, k, 1)), enc_m.get((feat, k, 2))
            if c1 and c1["gap"]:
                p(f"| {feat} | {k} | {c1['n']} | gap (fewer descriptors than K) | | | | | |")
                continue
            if not c1 or not e1:
                continue
            p(f"| {feat} | {k} | {c1['n']} | {c1['cpu']:.2f} | {1000 * c1['cpu'] / max(c1['n'], 1):.3f} | "
              f"{scale(c1, c2):.2f}x | {e1['cpu']:.2f} | {1e6 * e1['cpu'] / max(e1['n'], 1):.1f} | {scale(e1, e2):.2f}x |")
    p("")
    ntr = {}
    for (c, k), pts in train_m.items():
        ns = sorted({n for (n, t) in pts})
        ntr[(c, k)] = ns
    p(f"Train, classify, smooth, score: the demo's kind of building (bin/synth "
      f"{meta.get('learn_opts', '')}), us + fpfh histograms of each K. Train is measured at half and all of the "
      f"training frames; its CPU is extrapolated to Sequence 1's {SEQ1:,} frames from the two largest as a power "
      "of the frames with the measured exponent (at least 1). Classify, smooth and score are scaled per test frame.")
    p("")
    p("| classifier | K | train frames | train CPU s (half, all) | exponent measured (used) | train CPU s at "
      f"{SEQ1:,} | speed-up 1->2 | classify CPU ms per frame | speed-up 1->2 |")
    p("|---|---:|---|---|---|---:|---:|---:|---:|")

    def train_at(c, k, n):
        """train CPU s at n frames, the exponent measured and used; None when not measured"""
        pts = train_m.get((c, k))
        if not pts:
            return None
        ns = sorted({x for (x, t) in pts if t == 1})
        if len(ns) < 2:
            return None
        lo, hi = pts[(ns[-2], 1)]["cpu"], pts[(ns[-1], 1)]["cpu"]
        b = math.log(hi / lo) / math.log(ns[-1] / ns[-2]) if lo > 0 and hi > 0 else 1.0
        bu = max(1.0, b)
        return hi * (n / ns[-1]) ** bu, b, bu, ns, lo, hi

    def train_scale(c, k):
        pts = train_m.get((c, k), {})
        ns = sorted({x for (x, t) in pts})
        if not ns or (ns[-1], 2) not in pts:
            return 1.0
        return scale(pts[(ns[-1], 1)], pts[(ns[-1], 2)])

    for c in clss:
        for k in dicts:
            t = train_at(c, k, SEQ1)
            if t is None:
                continue
            v, b, bu, ns, lo, hi = t
            q1, q2 = cls_m.get((c, k, 1)), cls_m.get((c, k, 2))
            p(f"| {c} | {k} | {ns[-2]}, {ns[-1]} | {lo:.2f}, {hi:.2f} | {b:.2f} ({bu:.2f}) | {v:.1f} | "
              f"{train_scale(c, k):.2f}x | {1000 * q1['cpu'] / q1['frames']:.2f} | {scale(q1, q2):.2f}x |")
    p("")

    # ------------------------------------------------------------------ the bill
    # Every component: (cell, stage, CPU s at 1 thread, 1->2 speed-up, serial chain label)
    def bill(src, mode):
        comps = []  # dict(cell, stage, cpu, r)

        def add(cell, stage, cpu, r):  # r: the measured 1 -> 2 thread speed-up; None: a serial stage
            comps.append(dict(cell=cell, stage=stage, cpu=cpu, r=r))

        gaps, lower = [], False
        for det in dets:
            d1, d2 = det_m.get((src, det, 1)), det_m.get((src, det, 2))
            if d1:
                add(f"detect {det}", "detect", d1["cpu"] / d1["frames"] * NFRAMES, scale(d1, d2))
        big_k = max(dicts) if dicts else 0
        for det in dets:
            for feat in feats:
                cell = f"{det} + {feat}"
                b1 = desc_m.get((src, det, feat, "bounded", 1))
                b2 = desc_m.get((src, det, feat, "bounded", 2))
                if not b1:
                    continue
                r = scale(b1, b2)
                if mode == "exact":
                    e, to = per_frame(src, det, feat, "exact")
                    if e is None:
                        return None, None, None
                    lower = lower or to
                    add(cell, "describe", e * NFRAMES, r)
                else:
                    add(cell, "describe", b1["cpu"] / b1["frames"] * NFRAMES, r)
                dpf = b1["n"] / b1["frames"]
                m = mrg_m.get(feat)
                if m and m["n"] > 0:  # only with SHARDS: kept apart
                    add(cell, "merge (SHARDS)", m["cpu"] / m["n"] * dpf * NFRAMES, None)
                n_paper = min(max_samples, dpf * SEQ1) if max_samples > 0 else dpf * SEQ1
                for k in dicts:
                    c1, c2 = clu_m.get((feat, k, 1)), clu_m.get((feat, k, 2))
                    e1, e2 = enc_m.get((feat, k, 1)), enc_m.get((feat, k, 2))
                    if n_paper < k or not c1 or c1["gap"] or not e1:
                        gaps.append(f"{cell} K={k}")
                        continue
                    add(cell, "cluster", c1["cpu"] / c1["n"] * n_paper, scale(c1, c2))
                    add(cell, "encode", e1["cpu"] / e1["n"] * dpf * NFRAMES, scale(e1, e2))
                    for c in clss:
                        t = train_at(c, k, SEQ1)
                        q1, q2 = cls_m.get((c, k, 1)), cls_m.get((c, k, 2))
                        if t is None or not q1:
                            gaps.append(f"{cell} K={k} {c} (not measured)")
                            continue
                        add(cell, "train", t[0], train_scale(c, k))
                        add(cell, "classify", q1["cpu"] / q1["frames"] * SEQ2, scale(q1, q2))
                        for sm in smooths:
                            s = smooth_m.get((sm, c, k))
                            if s:
                                add(cell, "smooth", s["cpu"] / s["frames"] * SEQ2, None)
                        s = score_m.get((c, k))
                        if s:
                            add(cell, "score", n_smooth_cells * s["cpu"] / s["frames"] * SEQ2, None)
        for g in glob:
            cell = f"global {g}"
            b1, b2 = desc_m.get((src, "-", g, "bounded", 1)), desc_m.get((src, "-", g, "bounded", 2))
            if not b1 or not dicts:
                continue
            add(cell, "describe", b1["cpu"] / b1["frames"] * NFRAMES, scale(b1, b2))
            dim = b1["dim"] or big_k
            for c in clss:  # train and classify of a global histogram: the largest K's, scaled by dim / K
                t = train_at(c, big_k, SEQ1)
                q1, q2 = cls_m.get((c, big_k, 1)), cls_m.get((c, big_k, 2))
                if t is None or not q1:
                    continue
                add(cell, "train", t[0] * dim / big_k, train_scale(c, big_k))
                add(cell, "classify", q1["cpu"] / q1["frames"] * SEQ2 * dim / big_k, scale(q1, q2))
                for sm in smooths:
                    s = smooth_m.get((sm, c, big_k))
                    if s:
                        add(cell, "smooth", s["cpu"] / s["frames"] * SEQ2, None)
                s = score_m.get((c, big_k))
                if s:
                    add(cell, "score", n_smooth_cells * s["cpu"] / s["frames"] * SEQ2, None)
        return comps, gaps, lower

    STAGES = ["detect", "describe", "cluster", "encode", "train", "classify", "smooth", "score"]

    def eff(c):
        """a job's parallel efficiency: the measured 2-thread speed-up / 2 (at most 1); a serial stage uses one core"""
        return 1.0 if c["r"] is None else min(1.0, c["r"] / 2.0)

    def job_wall(c, cores):
        """wall s of a job on `cores` threads: serial stages on one core"""
        return c["cpu"] if c["r"] is None else c["cpu"] / (cores * eff(c))

    def cost(comps, cores, with_merge=False):
        """CPU s and wall s of the jobs run one after the other, each on `cores` threads"""
        cpu = wall = 0.0
        for c in comps:
            if c["stage"] == "merge (SHARDS)" and not with_merge:
                continue
            cpu += c["cpu"]
            wall += job_wall(c, cores)
        return cpu, wall

    summary = {}
    for src in sources:
        for mode in ("bounded", "exact"):
            comps, gaps, lower = bill(src, mode)
            if comps is None:
                continue
            summary[(src, mode)] = (comps, gaps, lower)
    if not summary:
        p("No bill: nothing measured.")
        print("\n".join(out))
        return 0

    for src in sources:
        if (src, "bounded") not in summary:
            continue
        comps_b, gaps, _ = summary[(src, "bounded")]
        ex = summary.get((src, "exact"))
        p(f"## The bill from the {'real' if src == 'real' else 'synthetic'} frames, ViDRILO Sequences 1 + 2 "
          f"({NFRAMES:,} frames)")
        p("")
        p(f"CPU hours at 1 thread, per cell (detector x feature, over its {len(dicts)} K x {len(clss)} classifiers x "
          f"{n_smooth_cells} smoothings; a detector's detect is shared by its features and has a row of its own). "
          f"Wall here: {ncores} cores, each stage's CPU over its measured 1 -> 2 thread speed-up. Wall on a "
          f"{node_cores}-core node: the same cores as here, each stage's CPU / ({node_cores} x its measured 2-thread "
          "efficiency, speed-up / 2), serial stages on one core.")
        p("")
        p("| cell | " + " | ".join(STAGES) + " | **CPU h bounded** | CPU h exact | wall h here (bounded) | "
          f"wall h {node_cores} cores (bounded) | wall h here (exact) |")
        p("|---|" + "---:|" * (len(STAGES) + 5))
        cells = []
        for c in comps_b:
            if c["cell"] not in cells:
                cells.append(c["cell"])
        tot = defaultdict(float)
        tot_b = tot_e = tot_wh = tot_wn = tot_whe = 0.0
        cell_cpu = {}
        for cell in cells:
            cb = [c for c in comps_b if c["cell"] == cell]
            per = defaultdict(float)
            for c in cb:
                if c["stage"] in STAGES:
                    per[c["stage"]] += c["cpu"]
            cpu_b, wh = cost(cb, ncores)
            _, wn = cost(cb, node_cores)
            if ex:
                ce = [c for c in ex[0] if c["cell"] == cell]
                cpu_e, whe = cost(ce, ncores)
            else:
                cpu_e = whe = None
            cell_cpu[cell] = cpu_b
            for s in STAGES:
                tot[s] += per[s]
            tot_b += cpu_b
            tot_wh += wh
            tot_wn += wn
            if cpu_e is not None:
                tot_e += cpu_e
                tot_whe += whe
            p(f"| {cell} | " + " | ".join(hours(per[s]) if per[s] else "" for s in STAGES) +
              f" | **{hours(cpu_b)}** | {hours(cpu_e)} | {hours(wh)} | {hours(wn)} | {hours(whe)} |")
        lower = ex[2] if ex else False
        p(f"| **total** | " + " | ".join(f"**{hours(tot[s])}**" for s in STAGES) +
          f" | **{hours(tot_b)}** | **{'>= ' if lower else ''}{hours(tot_e) if ex else '–'}** | **{hours(tot_wh)}** | "
          f"**{hours(tot_wn)}** | **{'>= ' if lower else ''}{hours(tot_whe) if ex else '–'}** |")
        p("")
        if gaps:
            p(f"- Not priced (gaps: fewer descriptors than K in Sequence 1, or not measured): {', '.join(gaps)}.")
        p(f"- Bounded: {tot_b / 3600:.1f} CPU h; {tot_wh / 3600:.1f} h of wall time on this {ncores}-core machine; "
          f"{tot_wn / 3600:.1f} h on one {node_cores}-core node. With every core free and perfect scaling it would be "
          f"{tot_b / ncores / 3600:.1f} h here and {tot_b / node_cores / 3600:.1f} h on the node (CPU / cores, "
          "the lower bound): the measured speed-ups are low when other processes hold the cores (load average "
          f"{meta.get('load_start', '?')} at the start).")
        if ex:
            p(f"- Exact: {'>= ' if lower else ''}{tot_e / 3600:.1f} CPU h; {'>= ' if lower else ''}"
              f"{tot_whe / 3600:.1f} h of wall time here (exact describe is measured at 1 thread: its speed-up is "
              "taken from bounded mode's).")
        goal = 24 * 3600
        if tot_wh <= goal:
            p(f"- **Goal met**: the bounded grid takes {tot_wh / 3600:.1f} h <= 24 h on this {ncores}-core machine.")
        else:
            p(f"- **Goal missed**: the bounded grid takes {tot_wh / 3600:.1f} h > 24 h on this {ncores}-core machine "
              f"({tot_wh / goal:.1f}x the goal). Where the time goes:")
            st = sorted(((tot[s], s) for s in STAGES), reverse=True)
            p("  - by stage: " + "; ".join(f"{s} {v / 3600:.1f} CPU h ({100 * v / tot_b:.0f} %)" for v, s in st if v > 0))
            top = sorted(((v, c) for c, v in cell_cpu.items()), reverse=True)[:5]
            p("  - top cells: " + "; ".join(f"{c} {v / 3600:.1f} CPU h ({100 * v / tot_b:.0f} %)" for v, c in top))
            top_c = sorted((c for c in comps_b if c["stage"] in STAGES), key=lambda c: -c["cpu"])[:5]
            p("  - top single jobs: " + "; ".join(f"{c['cell']} {c['stage']} {c['cpu'] / 3600:.1f} CPU h"
                                                 for c in top_c))
        p("")

        # ---- SHARDS on a cluster
        p(f"### Through SHARDS on a cluster: N nodes x {node_cores} cores, SHARDS={shards}, THREADS={node_cores} "
          "(bounded mode)")
        p("")
        p("detect, describe and encode are split into SHARDS jobs per sequence, each joined by one merge job (the "
          "descriptors' merge is priced per descriptor from the merge of two describe shards measured here, its CPU on "
          "one core (process start included: an upper bound); the keypoints' and "
          "histograms' merges are not priced); cluster, train, classify, smooth and score stay one job per cell "
          f"(docs/cluster.md). Each job: {node_cores} threads at the measured 2-thread efficiency. The wall time is "
          "the larger of the throughput bound (all CPU over all cores) and the longest chain of one cell "
          "(Sequence 2's shards at min(SHARDS, N) nodes at once, its merge, cluster, encode, train, classify, "
          "smooth, score).")
        p("")
        p("| nodes | cores | throughput bound h | longest chain h | **wall h** | chain of |")
        p("|---:|---:|---:|---:|---:|---|")
        for nn in nodes:
            cores = nn * node_cores
            # throughput: every job's core-seconds (CPU / efficiency) over all the cores
            thr = sum(c["cpu"] / eff(c) for c in comps_b) / cores
            best, best_cell = 0.0, "–"
            par = min(shards, nn)  # shards of one sequence running at once, a node each
            for cell in cells:
                if cell.startswith("detect "):
                    continue
                by = defaultdict(list)
                for c in comps_b:
                    if c["cell"] == cell:
                        by[c["stage"]].append(c)
                chain = 0.0
                det = cell.split(" + ")[0] if " + " in cell else None
                for c in comps_b:  # Sequence 2's detect, in shards
                    if det and c["cell"] == f"detect {det}":
                        chain += job_wall(c, node_cores) * SEQ2 / NFRAMES / par
                for s in ("describe", "encode"):  # Sequence 2's share, in shards (encode: one K)
                    if by[s]:
                        c = max(by[s], key=lambda c: c["cpu"])
                        chain += job_wall(c, node_cores) * SEQ2 / NFRAMES / par
                if by["merge (SHARDS)"]:  # Sequence 2's descriptors merged: its CPU, on one core
                    chain += by["merge (SHARDS)"][0]["cpu"] * SEQ2 / NFRAMES
                for s in ("cluster", "train", "classify", "smooth", "score"):  # one job each, the longest
                    if by[s]:
                        chain += max(job_wall(c, node_cores) for c in by[s])
                if chain > best:
                    best, best_cell = chain, cell
            p(f"| {nn} | {cores} | {thr / 3600:.2f} | {best / 3600:.2f} | **{max(thr, best) / 3600:.2f}** | "
              f"{best_cell} |")
        p("")
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
