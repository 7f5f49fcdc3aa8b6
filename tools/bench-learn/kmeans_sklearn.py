#!/usr/bin/env python3
"""scikit-learn's KMeans on the sample bench-learn clustered (bench-learn --dump-sample FILE.npy).

Runs KMeans(n_clusters=K, init="k-means++" (greedy, sklearn's default), n_init=1,
algorithm="lloyd", tol, max_iter) with random_state = seed, seed+1, ... and prints,
per run, sklearn's inertia_, n_iter_ and the wall time of fit(), then the means.
"inertia (f64)" recomputes the inertia of sklearn's centroids in float64 with the
exact nearest centroid of every row (sklearn works in float32 on float32 data),
the figure to compare with bench-learn's (its inertia sums exact float32
squared distances in double).
Usage: kmeans_sklearn.py SAMPLE.npy [-k K] [--seed S] [--runs R] [--max-iter N] [--tol T] [--threads T]
A raw float32 file (not .npy) needs --dim.
"""
import argparse
import os
import sys
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sample", help="float32 2-D .npy (bench-learn --dump-sample), or raw float32 with --dim")
    ap.add_argument("--dim", type=int, default=0, help="row length of a raw float32 file")
    ap.add_argument("-k", "--k", type=int, default=50, help="number of clusters (default 50)")
    ap.add_argument("--seed", type=int, default=1, help="random_state of the first run (default 1)")
    ap.add_argument("--runs", type=int, default=1, help="runs, random_state seed .. seed+runs-1 (default 1)")
    ap.add_argument("--max-iter", type=int, default=100, help="max_iter (default 100, as semloc's cluster stage)")
    ap.add_argument("--tol", type=float, default=1e-4, help="tol (default 1e-4, sklearn's and semloc's)")
    ap.add_argument("--threads", type=int, default=0,
                    help="OpenMP threads of sklearn (threadpoolctl; default 0 = sklearn's default, all cores)")
    a = ap.parse_args()

    import numpy as np
    from sklearn.cluster import KMeans
    import sklearn

    if a.sample.endswith(".npy"):
        x = np.load(a.sample)
    else:
        if a.dim <= 0:
            sys.exit("kmeans_sklearn.py: raw float32 input needs --dim")
        x = np.fromfile(a.sample, dtype="<f4").reshape(-1, a.dim)
    if x.dtype != np.float32 or x.ndim != 2:
        sys.exit("kmeans_sklearn.py: expected a 2-D float32 array, got %s %s" % (x.dtype, x.shape))
    x = np.ascontiguousarray(x)
    x64 = x.astype(np.float64)
    xx = (x64 * x64).sum(axis=1)

    def exact_inertia(c):
        c64 = c.astype(np.float64)
        best = np.full(len(x64), np.inf)
        step = 8192
        for i in range(0, len(x64), step):
            d = xx[i:i + step, None] - 2.0 * x64[i:i + step] @ c64.T + (c64 * c64).sum(axis=1)[None, :]
            best[i:i + step] = np.maximum(d.min(axis=1), 0.0)
        return best.sum()

    limiter = None
    if a.threads > 0:
        try:
            from threadpoolctl import threadpool_limits
            limiter = threadpool_limits(limits=a.threads)
        except ImportError:
            os.environ["OMP_NUM_THREADS"] = str(a.threads)  # too late for a loaded OpenMP; best effort
    print("kmeans_sklearn: scikit-learn %s, sample %s: %d x %d, K %d, max_iter %d, tol %g%s" %
          (sklearn.__version__, a.sample, x.shape[0], x.shape[1], a.k, a.max_iter, a.tol,
           ", %d thread(s)" % a.threads if a.threads > 0 else ""))
    print()
    print("| random_state | iterations | inertia (sklearn) | inertia (f64) | wall s |")
    print("|---:|---:|---:|---:|---:|")
    ins, its, ts = [], [], []
    for r in range(a.runs):
        km = KMeans(n_clusters=a.k, init="k-means++", n_init=1, algorithm="lloyd", tol=a.tol,
                    max_iter=a.max_iter, random_state=a.seed + r)
        t0 = time.perf_counter()
        km.fit(x)
        t = time.perf_counter() - t0
        e = exact_inertia(km.cluster_centers_)
        print("| %d | %d | %.9g | %.9g | %.3f |" % (a.seed + r, km.n_iter_, km.inertia_, e, t))
        sys.stdout.flush()
        ins.append(e)
        its.append(km.n_iter_)
        ts.append(t)
    print()
    print("sklearn: runs %d, mean inertia %.9g (f64), mean iterations %.2f, mean wall %.3f s, min wall %.3f s" %
          (a.runs, sum(ins) / len(ins), sum(its) / len(its), sum(ts) / len(ts), min(ts)))
    del limiter


if __name__ == "__main__":
    main()
