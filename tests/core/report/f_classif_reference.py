#!/usr/bin/env python3
"""scikit-learn's one-way ANOVA F (sklearn.feature_selection.f_classif) of the
rows of a text file, for tests/core/report/figures_test.cpp.

Input: one frame per line, "label v1 v2 ... vD" (label an integer; the values
as %.9g, float32 exactly). Output: D lines, the F of each column (%.17g;
"nan" for an undefined one, "inf" for an infinite one)."""
import sys
import warnings

import numpy as np
from sklearn.feature_selection import f_classif

rows = [line.split() for line in open(sys.argv[1]) if line.strip()]
y = np.array([int(r[0]) for r in rows])
X = np.array([[float(v) for v in r[1:]] for r in rows], dtype=np.float32).astype(np.float64)
with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # constant columns: 0/0, which is what the test checks
    F, _ = f_classif(X, y)
for f in F:
    print("nan" if np.isnan(f) else "inf" if np.isinf(f) else "%.17g" % f)
