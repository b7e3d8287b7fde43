"""Helpers of the dynamic-model tests (imported by name: tests/ has no packages)."""

import numpy as np


def apply_branch(frame):
    """Rows up to the largest pedal travel (the apply branch of an apply-release record)."""
    i = int(np.argmax(frame["pedal_travel_mm"].to_numpy()))
    return frame.iloc[: i + 1]


def value_at(frame, x_col, x, y_col):
    """y on the apply branch where x first reaches x (None if it never does)."""
    a = apply_branch(frame)
    xs, ys = a[x_col].to_numpy(), a[y_col].to_numpy()
    k = np.nonzero(xs >= x)[0]
    if len(k) == 0:
        return None
    i = int(k[0])
    if i == 0 or xs[i] == xs[i - 1]:
        return float(ys[i])
    return float(np.interp(x, [xs[i - 1], xs[i]], [ys[i - 1], ys[i]]))


