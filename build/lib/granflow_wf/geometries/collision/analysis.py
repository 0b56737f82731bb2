"""One binary collision from a collision run's samples: when contact began and ended, and the
velocities just before and just after, from which e, the contact time and the impulses follow.
"""
from __future__ import annotations

import numpy as np
import pandas as pd


def contact(samples: pd.DataFrame, contact_distance: float, g: float = 0.0) -> dict:
    """The single contact in ``samples`` (one sample a step).

    Start and end times are interpolated linearly in the centre distance between the samples
    that bracket them. Velocities before and after are the last free-flight sample before the
    contact and the first after it, carried to the contact times under gravity ``g``.
    """
    s = samples
    r = np.hypot(s.x1 - s.x2, s.y1 - s.y2).to_numpy()
    inside = r < contact_distance
    if not inside.any():
        raise ValueError("the bodies never touched")
    i1 = int(np.argmax(inside))
    after = np.nonzero(~inside[i1:])[0]
    if i1 == 0 or len(after) == 0:
        raise ValueError("the samples do not bracket the contact: start apart and run until they separate")
    i2 = i1 + int(after[0])
    t = s.t.to_numpy()

    def crossing(a, b):
        return t[a] + (contact_distance - r[a]) / (r[b] - r[a]) * (t[b] - t[a])

    t_start, t_end = crossing(i1 - 1, i1), crossing(i2 - 1, i2)
    pre, post = s.iloc[i1 - 1], s.iloc[i2]
    v1_in = np.array([pre.vx1, pre.vy1 - g * (t_start - pre.t)])
    v1_out = np.array([post.vx1, post.vy1 + g * (post.t - t_end)])
    v2_in, v2_out = np.array([pre.vx2, pre.vy2]), np.array([post.vx2, post.vy2])
    n_in = np.array([pre.x1 - pre.x2, pre.y1 - pre.y2])
    n_out = np.array([post.x1 - post.x2, post.y1 - post.y2])
    n_in, n_out = n_in / np.linalg.norm(n_in), n_out / np.linalg.norm(n_out)
    vn_in, vn_out = (v1_in - v2_in) @ n_in, (v1_out - v2_out) @ n_out
    return dict(
        t_start=t_start, t_end=t_end, duration=t_end - t_start, e=-vn_out / vn_in,
        v1_in=v1_in, v1_out=v1_out, v2_in=v2_in, v2_out=v2_out,
        w1_in=pre.w1, w1_out=post.w1, w2_in=pre.w2, w2_out=post.w2,
        n_in=n_in, n_out=n_out, during=s.iloc[i1:i2],
    )
