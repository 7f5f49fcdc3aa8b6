#!/usr/bin/env python3
"""Independent numpy implementation of encode's encoders (bow, soft, vlad) and
spatial pyramid (docs/encoders.md), to check a histograms artifact against.

  encoders_reference.py DESCRIPTORS.h5 DICTIONARY.h5 HISTOGRAMS.h5 [KEYPOINTS.h5]

Reads the encoding from the histograms' recipe ("encoding": {encoder, params,
pyramid}; plain bow when absent), recomputes every frame's row in float64 and
exits 1 (printing the worst rows) unless each matches to 1e-6 relative (plus
1e-7 absolute). Used by tests/core/pipeline/encoders_test.cpp.
"""
import json
import math
import sys

import h5py
import numpy as np


def s(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def nearest(x, c):
    d2 = ((x[:, None, :] - c[None, :, :]) ** 2).sum(-1)
    return d2, d2.argmin(1)  # ties: the first (lower) index


def bow(x, c, p):
    k = len(c)
    if len(x) == 0:
        return np.zeros(k)
    _, nn = nearest(x, c)
    return np.bincount(nn, minlength=k) / len(x)


def auto_sigma(c):
    d2 = ((c[:, None, :] - c[None, :, :]) ** 2).sum(-1)
    np.fill_diagonal(d2, np.inf)
    return float(np.median(np.sqrt(d2.min(1))))


def soft(x, c, p):
    k = len(c)
    h = np.zeros(k)
    if len(x) == 0:
        return h
    sigma = p["sigma"] if p["sigma"] > 0 else auto_sigma(c)
    m = min(p["knn"], k)
    d2, _ = nearest(x, c)
    for row in d2:
        idx = np.argsort(row, kind="stable")[:m]
        w = np.exp(-(row[idx] - row[idx].min()) / (2 * sigma * sigma))
        h[idx] += w / w.sum()
    return h / h.sum()


def vlad(x, c, p):
    k, d = c.shape
    v = np.zeros((k, d))
    if len(x) == 0:
        return v.ravel()
    _, nn = nearest(x, c)
    for i, j in enumerate(nn):
        v[j] += x[i] - c[j]
    v = np.sign(v) * np.abs(v) ** p["power"]
    if p["intra"]:
        n = np.linalg.norm(v, axis=1, keepdims=True)
        v = np.where(n > 0, v / np.where(n > 0, n, 1), 0)
    v = v.ravel()
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


ENCODERS = {"bow": (bow, True), "soft": (soft, True), "vlad": (vlad, False)}


def parse_pyramid(spec):
    if spec == "none":
        return [], []
    grids, _, depth = spec.partition("+")
    out = [tuple(int(t) for t in g.split("x")) for g in grids.split(",")]
    edges = [float(e) for e in depth[len("depth="):].split(",")] if depth else []
    return out, edges


def weights(grids):
    levels = [int(math.floor(math.log2(max(c, r)))) for c, r in grids]
    L = max(levels)
    w = np.array([2.0 ** -L if l == 0 else 2.0 ** -(L - l + 1) for l in levels])
    return w / w.sum()


def positions(xyz, index, cam):
    W = cam["width"]
    col = np.where(index >= 0, index % W + 0.5, cam["fx"] * xyz[:, 0] / xyz[:, 2] + cam["cx"] + 0.5)
    row = np.where(index >= 0, index // W + 0.5, cam["fy"] * xyz[:, 1] / xyz[:, 2] + cam["cy"] + 0.5)
    return col, row, xyz[:, 2].astype(np.float64)


def encode_frame(f, x, c, p, grids, edges, pos):
    fn, l1 = ENCODERS[f]
    if not grids:
        return fn(x, c, p)
    col, row, z = pos
    bands = len(edges) + 1
    band = np.searchsorted(np.array(edges), z, side="right") if edges else np.zeros(len(x), int)
    parts = []
    w = weights(grids)
    for (C, R), wg in zip(grids, w):
        ci = np.clip(np.floor(col * C / W_), 0, C - 1).astype(int)
        ri = np.clip(np.floor(row * R / H_), 0, R - 1).astype(int)
        cell = (ri * C + ci) * bands + band
        for q in range(C * R * bands):
            sel = cell == q
            e = fn(x[sel], c, p)
            if sel.sum() == 0:
                e = np.zeros_like(e)
            parts.append(e * wg * (sel.sum() / len(x) if l1 else 1.0))
    v = np.concatenate(parts)
    if not l1:
        n = np.linalg.norm(v)
        v = v / n if n > 0 else v
    return v


def main():
    global W_, H_
    dpath, kpath, hpath = sys.argv[1:4]
    kp = h5py.File(sys.argv[4], "r") if len(sys.argv) > 4 else None
    D = h5py.File(dpath, "r")
    K = h5py.File(kpath, "r")
    Hf = h5py.File(hpath, "r")
    recipe = json.loads(s(Hf.attrs["recipe"]))
    enc = recipe.get("encoding", {"encoder": "bow", "params": {}, "pyramid": "none"})
    if s(Hf.attrs["encoding"]) != enc["encoder"]:
        sys.exit("encoding attribute %s, recipe's encoder %s" % (s(Hf.attrs["encoding"]), enc["encoder"]))
    cam = json.loads(s(D.attrs["recipe"]))["camera"]
    W_, H_ = cam["width"], cam["height"]
    grids, edges = parse_pyramid(enc["pyramid"])
    c = K["centroids"][:].astype(np.float64)
    off = D["descriptors/offsets"][:]
    vals = D["descriptors/values"][:].astype(np.float64)
    kpi = D["descriptors/keypoint"][:]
    rows = Hf["histograms"][:].astype(np.float64)
    if kp is not None:
        koff = kp["keypoints/offsets"][:]
        kxyz = kp["keypoints/xyz"][:].astype(np.float64)
        kidx = kp["keypoints/index"][:]
    bad = 0
    worst = 0.0
    for i in range(len(off) - 1):
        x = vals[off[i]:off[i + 1]]
        pos = None
        if grids:
            k = kpi[off[i]:off[i + 1]] + koff[i]
            pos = positions(kxyz[k], kidx[k], cam)
        want = encode_frame(enc["encoder"], x, c, enc["params"], grids, edges, pos)
        got = rows[i]
        if got.shape != want.shape:
            sys.exit("frame %d: %d values, expected %d" % (i, got.size, want.size))
        err = np.abs(got - want) - (1e-6 * np.abs(want) + 1e-7)
        worst = max(worst, float(np.abs(got - want).max()))
        if (err > 0).any():
            bad += 1
            j = int(err.argmax())
            print("frame %d: value %d is %r, numpy gives %r" % (i, j, got[j], want[j]))
    print("%s %s: %d frames x %d values, largest difference %.3g, %d frames off" %
          (enc["encoder"], enc["pyramid"], len(off) - 1, rows.shape[1], worst, bad))
    sys.exit(1 if bad else 0)


main()
