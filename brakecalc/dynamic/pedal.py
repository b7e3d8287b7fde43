"""Friction at the pedal: the pivot's bushing and the booster's input, between pad and linkage.

The pedal is massless in the model, so a friction between its pad and the linkage is a
rate-independent operator on the drive, and needs no state in the kernel:

* **travel drive** (the robot sets the pad travel): the linkage moves as it would without the
  friction, and the robot feels the friction on top, :func:`friction_under_travel`;
* **force drive** (a force on the pad): the linkage feels the pad force less the friction, and
  does not move while the difference stays within it, :func:`force_through_friction`.

The friction is ``f = F_0 + μ_p F_link``: a Coulomb part and a part that grows with the pedal
force, because the pivot's load grows with it (pin load ≈ the pad force times (1 + the pedal
ratio); friction torque μ r_pin times that load, over the pad lever: ``μ_p = μ r_pin (1 + i) /
L_pad``, about 0.01-0.05 for a steel pin in a polymer bushing). The thesis measured no pedal
friction: the parameters are assumed, and the effect is out of the default model.

Usage::

    F_pad = F_link + friction_under_travel(s_pad, F_link, F_0, mu_p)
    F_link = force_through_friction(F_pad, F_0, mu_p)       # the kernel's drive
"""

from __future__ import annotations

import numpy as np

__all__ = ["friction_under_travel", "force_through_friction", "PRESLIDING_TRAVEL"]

#: Pad travel over which the friction builds up after a reversal (pre-sliding displacement of
#: the bushing's compliance) [m]; 0.2 mm, small against the 1-2 mm a pedal-feel measurement
#: resolves
PRESLIDING_TRAVEL = 2e-4


def friction_under_travel(s_pad, F_link, F_0: float, mu_p: float,
                          presliding: float = PRESLIDING_TRAVEL) -> np.ndarray:
    r"""Friction force at the pad when its travel is imposed [N].

    An elasto-plastic (Dahl-type) element: between reversals the friction builds up with the
    travel at the stiffness ``f / δ`` and stays at ±f while the pad slides; in a hold it keeps
    its value (the pad sticks).

    .. math:: F_{f,n} = \mathrm{clip}\left(F_{f,n-1} + \frac{f_n}{\delta}(s_n - s_{n-1}),
              -f_n, f_n\right), \qquad f_n = F_0 + \mu_p |F_{link,n}|

    Parameters
    ----------
    s_pad : array_like
        Pad travel at each time [m]
    F_link : array_like
        Pad force the linkage needs at each time, without the friction [N]
    F_0 : float
        Coulomb friction at the pad [N]
    mu_p : float
        Friction per newton of pedal force [-]
    presliding : float
        Travel over which the friction builds up after a reversal [m]

    Returns
    -------
    numpy.ndarray
        Friction force, positive against an apply [N]

    Examples
    --------
    >>> s = np.array([0.0, 1e-3, 2e-3, 2e-3, 1.9e-3, 1e-3])
    >>> np.round(friction_under_travel(s, np.full(6, 100.0), 10.0, 0.05), 9).tolist()
    [0.0, 15.0, 15.0, 15.0, 7.5, -15.0]
    """
    s = np.asarray(s_pad, dtype=float).tolist()
    width = (F_0 + mu_p * np.abs(np.asarray(F_link, dtype=float))).tolist()
    out = [0.0] * len(s)
    F_f = 0.0
    for n in range(1, len(s)):
        f = width[n]
        F_f = min(max(F_f + f / presliding * (s[n] - s[n - 1]), -f), f)
        out[n] = F_f
    return np.array(out)


def force_through_friction(F_pad, F_0: float, mu_p: float) -> np.ndarray:
    r"""Force that reaches the linkage from the force on the pad [N] (play operator).

    The pad moves only when the pad force exceeds what the linkage pushes back with by the
    friction; in between it sticks and the linkage's force stays where it was (the rigid limit
    of :func:`friction_under_travel`'s pre-sliding).

    .. math:: F_{link,n} = \mathrm{clip}\left(F_{link,n-1}, F_{pad,n} - f_n, F_{pad,n} + f_n
              \right), \qquad f_n = F_0 + \mu_p |F_{link,n-1}|

    Parameters
    ----------
    F_pad : array_like
        Force on the pad at each time, from rest [N]
    F_0 : float
        Coulomb friction at the pad [N]
    mu_p : float
        Friction per newton of pedal force [-]

    Returns
    -------
    numpy.ndarray
        Force on the linkage [N], never below 0

    Examples
    --------
    >>> force_through_friction([0.0, 5.0, 110.0, 110.0, 100.0, 0.0], 5.0, 0.0).tolist()
    [0.0, 0.0, 105.0, 105.0, 105.0, 5.0]
    """
    x = np.asarray(F_pad, dtype=float).tolist()
    out = [0.0] * len(x)
    y = 0.0
    for n, x_n in enumerate(x):
        f = F_0 + mu_p * abs(y)
        y = max(min(max(y, x_n - f), x_n + f), 0.0)
        out[n] = y
    return np.array(out)
