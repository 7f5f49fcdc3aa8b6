#!/usr/bin/env python3
"""The independent side of the classifier cross-checks (svm_test.cpp, linear_test.cpp).

usage: sklearn_reference.py svc_intersection|linear_svc DIR

DIR holds train_x.txt, train_y.txt, test_x.txt (numpy.savetxt layout) and params.json;
the answer goes to DIR/reference.json:

svc_intersection  sklearn.svm.SVC(kernel='precomputed') on K(x, y) = sum_i min(x_i, y_i):
                  {"support": training rows of the SVs (sorted), "n_support": per class,
                   "mean_ovo": per test row and class the mean of the one-vs-one decision
                   values signed towards the class, "pred": labels}
linear_svc        sklearn.svm.LinearSVC(loss='squared_hinge', dual=True, multi_class='ovr',
                  intercept_scaling=1): {"weights": per class (sorted) coef then intercept
                  (two classes: -w, w), "decision": per test row and class, "pred": labels}
"""
import json
import sys
from pathlib import Path

import numpy as np
from sklearn.svm import SVC, LinearSVC


def load(d):
    x = np.loadtxt(d / "train_x.txt", ndmin=2)
    y = np.loadtxt(d / "train_y.txt", dtype=np.int64, ndmin=1)
    t = np.loadtxt(d / "test_x.txt", ndmin=2)
    p = json.loads((d / "params.json").read_text())
    return x, y, t, p


def intersection(a, b):
    return np.minimum(a[:, None, :], b[None, :, :]).sum(axis=2)


def svc_intersection(d):
    x, y, t, p = load(d)
    clf = SVC(kernel="precomputed", C=p["C"], tol=p["eps"], shrinking=True,
              class_weight=p.get("class_weight"), decision_function_shape="ovo")
    clf.fit(intersection(x, x), y)
    ovo = clf.decision_function(intersection(t, x))
    classes = list(clf.classes_)
    n = len(classes)
    if n == 2:  # sklearn's binary decision is positive for classes_[1]; ovo pairs (i, j) for i
        ovo = -ovo.reshape(-1, 1)
    mean = np.zeros((t.shape[0], n))
    k = 0
    for i in range(n):
        for j in range(i + 1, n):
            mean[:, i] += ovo[:, k]
            mean[:, j] -= ovo[:, k]
            k += 1
    mean /= max(n - 1, 1)
    return {"support": sorted(int(s) for s in clf.support_), "n_support": [int(v) for v in clf.n_support_],
            "mean_ovo": mean.tolist(), "pred": [int(v) for v in clf.predict(intersection(t, x))]}


def linear_svc(d):
    x, y, t, p = load(d)
    clf = LinearSVC(C=p["C"], loss="squared_hinge", dual=True, tol=p["eps"], multi_class="ovr",
                    fit_intercept=True, intercept_scaling=1.0, class_weight=p.get("class_weight"),
                    max_iter=p.get("max_iter", 100000), random_state=0)
    clf.fit(x, y)
    w = np.hstack([clf.coef_, clf.intercept_.reshape(-1, 1)])
    if len(clf.classes_) == 2:
        w = np.vstack([-w, w])
    dec = t @ w[:, :-1].T + w[:, -1]
    return {"weights": w.tolist(), "decision": dec.tolist(), "pred": [int(v) for v in clf.predict(t)]}


def main():
    mode, d = sys.argv[1], Path(sys.argv[2])
    out = {"svc_intersection": svc_intersection, "linear_svc": linear_svc}[mode](d)
    (d / "reference.json").write_text(json.dumps(out))


if __name__ == "__main__":
    main()
