#!/usr/bin/env python3
# The independent reference of encoder_fisher_test.cpp: the improved Fisher
# vector (Perronnin, Sanchez, Mensink, ECCV 2010) written out in numpy from
# the formulas of docs/encoders.md, for one set of descriptors.
# Usage: fisher_numpy.py DIR POWER MIN_POSTERIOR. Reads DIR/{meta.json,
# x.f32, w.f32, m.f32, v.f32}; writes DIR/fv.f64 (2 K D values).
import json
import sys

import numpy as np

d, power, min_post = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
meta = json.load(open(d + "/meta.json"))
n, dim, k = meta["n"], meta["dim"], meta["k"]
x = np.fromfile(d + "/x.f32", dtype=np.float32).reshape(n, dim).astype(np.float64)
w = np.fromfile(d + "/w.f32", dtype=np.float32).astype(np.float64)
mu = np.fromfile(d + "/m.f32", dtype=np.float32).reshape(k, dim).astype(np.float64)
var = np.fromfile(d + "/v.f32", dtype=np.float32).reshape(k, dim).astype(np.float64)
if n == 0:
    np.zeros(2 * k * dim).tofile(d + "/fv.f64")
    sys.exit(0)
sd = np.sqrt(var)
# log w_k N(x_i; mu_k, var_k), the full Gaussian log-density
diff = (x[:, None, :] - mu[None, :, :]) / sd[None, :, :]            # n x k x dim
logp = (np.log(w)[None, :] - 0.5 * np.sum(np.log(2 * np.pi * var), axis=1)[None, :]
        - 0.5 * np.sum(diff ** 2, axis=2))                           # n x k
top = logp.max(axis=1, keepdims=True)
gamma = np.exp(logp - (top + np.log(np.exp(logp - top).sum(axis=1, keepdims=True))))
gamma[gamma < min_post] = 0.0
u = np.einsum("ik,ikd->kd", gamma, diff) / (n * np.sqrt(w)[:, None])
v = np.einsum("ik,ikd->kd", gamma, diff ** 2 - 1.0) / (n * np.sqrt(2 * w)[:, None])
fv = np.concatenate([u.ravel(), v.ravel()])
fv = np.sign(fv) * np.abs(fv) ** power
norm = np.linalg.norm(fv)
if norm > 0:
    fv = fv / norm
fv.astype(np.float64).tofile(d + "/fv.f64")
