#!/usr/bin/env python3
"""compare_h5.py A.h5 B.h5: two descriptor artifacts of the same keypoints
(e.g. describe --param backend=pcl and backend=native), frame by frame.

Prints one line of key=value: frames, described_a, described_b, common (rows
described in both), max_abs_diff (over every bin of the common rows),
not_identical (values not bit-identical), drops_differing (keypoints described in
one file only). Exit 0 when they match within 1e-5 with no drop differing, 3
otherwise."""
import sys

import h5py
import numpy as np


def rows(f):
    off = f["descriptors/offsets"][:]
    kp = f["descriptors/keypoint"][:]
    return off, kp, f["descriptors/values"]


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with h5py.File(sys.argv[1], "r") as fa, h5py.File(sys.argv[2], "r") as fb:
        oa, ka, va = rows(fa)
        ob, kb, vb = rows(fb)
        if len(oa) != len(ob):
            print(f"compare_h5: {sys.argv[1]} has {len(oa) - 1} frames, {sys.argv[2]} {len(ob) - 1}", file=sys.stderr)
            return 1
        worst, differing, drops, common = 0.0, 0, 0, 0
        for i in range(len(oa) - 1):
            a0, a1, b0, b1 = int(oa[i]), int(oa[i + 1]), int(ob[i]), int(ob[i + 1])
            ia = {int(k): r for r, k in enumerate(ka[a0:a1])}
            ib = {int(k): r for r, k in enumerate(kb[b0:b1])}
            drops += len(set(ia) ^ set(ib))
            both = sorted(set(ia) & set(ib))
            if not both:
                continue
            common += len(both)
            xa = va[a0:a1][[ia[k] for k in both]].astype(np.float64)
            xb = vb[b0:b1][[ib[k] for k in both]].astype(np.float64)
            worst = max(worst, float(np.abs(xa - xb).max()))
            differing += int((xa != xb).sum())
        print(f"frames={len(oa) - 1} described_a={len(ka)} described_b={len(kb)} common={common} "
              f"max_abs_diff={worst:.3g} not_identical={differing} drops_differing={drops}")
        return 0 if worst <= 1e-5 and drops == 0 else 3


if __name__ == "__main__":
    sys.exit(main())
