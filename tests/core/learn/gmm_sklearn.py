#!/usr/bin/env python3
# The independent reference of gmm_test.cpp: scikit-learn's
# GaussianMixture(covariance_type='diag') from the given initialization, with
# reg_covar = 0 (semloc floors the variances instead; the test data keep every
# variance above the floor, where the two are the same algorithm) and tol = 0
# (exactly max_iter EM iterations).
# Usage: gmm_sklearn.py DIR ITERATIONS... Reads DIR/{meta.json, x.f32, w0.f64,
# m0.f64, v0.f64}; writes, for each N of ITERATIONS, DIR/{sk_w, sk_m, sk_v,
# sk_ll}-N.f64 (sk_ll: lower_bound_, i.e. the mean log-likelihood before the
# last M-step, then score(X) of the result). Exit 77 when scikit-learn is missing.
import json
import sys
import warnings

try:
    import numpy as np
    from sklearn.mixture import GaussianMixture
except ImportError:
    sys.exit(77)

d = sys.argv[1]
meta = json.load(open(d + "/meta.json"))
n, dim, k = meta["n"], meta["dim"], meta["k"]
x = np.fromfile(d + "/x.f32", dtype=np.float32).reshape(n, dim).astype(np.float64)
w0 = np.fromfile(d + "/w0.f64")
m0 = np.fromfile(d + "/m0.f64").reshape(k, dim)
v0 = np.fromfile(d + "/v0.f64").reshape(k, dim)
for iters in map(int, sys.argv[2:]):
    gm = GaussianMixture(n_components=k, covariance_type="diag", weights_init=w0, means_init=m0,
                         precisions_init=1.0 / v0, reg_covar=0.0, tol=0.0, max_iter=iters, n_init=1,
                         init_params="random", random_state=0)  # every parameter is given: nothing drawn is used
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # ConvergenceWarning: tol = 0 never converges, as wanted
        gm.fit(x)
    assert gm.n_iter_ == iters, gm.n_iter_
    sfx = "-%d.f64" % iters
    gm.weights_.astype(np.float64).tofile(d + "/sk_w" + sfx)
    gm.means_.astype(np.float64).tofile(d + "/sk_m" + sfx)
    gm.covariances_.astype(np.float64).tofile(d + "/sk_v" + sfx)
    np.array([gm.lower_bound_, gm.score(x)], dtype=np.float64).tofile(d + "/sk_ll" + sfx)
