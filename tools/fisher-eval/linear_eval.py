#!/usr/bin/env python3
# Test balanced accuracy of a linear SVM (scikit-learn LinearSVC) on frame
# encodings: C chosen by stratified 5-fold CV on the training frames only
# (scoring balanced accuracy), then fit on all of them and scored once on the
# test frames.
# Usage: linear_eval.py TRAIN TEST
#   TRAIN/TEST: a fisher-eval prefix (PREFIX.f32 + PREFIX.labels.i32 + PREFIX.json)
#   or a histograms artifact (.h5, read with h5py: /histograms, /frames/label).
import json
import sys
import warnings

import numpy as np
from sklearn.metrics import balanced_accuracy_score
from sklearn.model_selection import GridSearchCV, StratifiedKFold
from sklearn.svm import LinearSVC


def load(src):
    if src.endswith(".h5"):
        import h5py
        with h5py.File(src, "r") as f:
            return f["histograms"][:].astype(np.float64), f["frames/label"][:]
    meta = json.load(open(src + ".json"))
    x = np.fromfile(src + ".f32", dtype=np.float32).reshape(meta["frames"], meta["dim"])
    return x.astype(np.float64), np.fromfile(src + ".labels.i32", dtype=np.int32)


xtr, ytr = load(sys.argv[1])
xte, yte = load(sys.argv[2])
keep_tr, keep_te = ytr >= 0, yte >= 0
xtr, ytr, xte, yte = xtr[keep_tr], ytr[keep_tr], xte[keep_te], yte[keep_te]
folds = min(5, min(c for c in np.bincount(ytr) if c > 0))  # every fold holds every class when it can
grid = GridSearchCV(LinearSVC(max_iter=20000), {"C": [0.01, 0.1, 1.0, 10.0, 100.0]},
                    cv=StratifiedKFold(n_splits=max(2, folds), shuffle=True, random_state=0),
                    scoring="balanced_accuracy")
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    grid.fit(xtr, ytr)
pred = grid.best_estimator_.predict(xte)
print(json.dumps({"train": sys.argv[1], "test": sys.argv[2], "dim": int(xtr.shape[1]), "C": grid.best_params_["C"],
                  "cv_balanced_accuracy": round(float(grid.best_score_), 4),
                  "test_balanced_accuracy": round(float(balanced_accuracy_score(yte, pred)), 4),
                  "test_accuracy": round(float(np.mean(pred == yte)), 4)}))
