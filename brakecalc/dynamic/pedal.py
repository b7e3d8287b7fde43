"""Friction at the pedal: the pivot's bushing and the booster's input, between pad and linkage.

The pedal is massless in the model, so a friction between its pad and the linkage is a
rate-independent operator on the drive, and needs no state in the kernel:

* **travel drive** (the robot sets the pad travel): the linkage moves as it would without the
  friction, and the robot feels the friction on top, :func:`friction_under_travel`;
* **force drive** (a force on the pad): the linkage feels the pad force less the friction, and
  does not move while the difference stays within it, :func:`force_through_friction`.

The friction is ``f = F_0 + μ_p F_link``: a Coulomb part and a part that grows with the pedal
force, because the pivot's load grows with it. The pad and the pushrod are on the same side of
the pivot (a lever of the second class), so the pin carries the pushrod force less the pad
force, ``(i - 1) F``; the friction torque ``μ r_pin (i - 1) F`` over the pad lever gives
``μ_p = μ r_pin (i - 1) / L_pad``: 0.001-0.015 for μ 0.05-0.3 and r_pin 5-10 mm on the thesis
pedal (i = 2.6, L_pad = 311.5 mm). The thesis measured no pedal friction: the parameters are
assumed, and the effect is out of the default model.

Usage::

    F_pad = F_link + friction_under_travel(s_pad, F_link, F_0, mu_p)
    F_link = force_through_friction(F_pad, F_0, mu_p)       # the kernel's drive
"""

from __future__ import annotations

import numpy as np

__all__ = ["friction_under_travel", "force_through_friction", "PRESLIDING_TRAVEL"]

#: Pad travel over which the friction builds up from zero to its sliding value (pre-sliding
#: displacement of the bushing's compliance; a full reversal, +f to -f, takes twice it) [m];
#: 0.2 mm, small against the 1-2 mm a pedal-feel measurement resolves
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
    of :func:`friction_under_travel`'s pre-sliding). Sliding, the friction is that of the
    linkage force reached, so each branch is solved in closed form and the result does not
    depend on how finely the drive is sampled:

    .. math:: F_{link} = \frac{F_{pad} - F_0}{1 + \mu_p} \text{ (apply)}, \qquad
              F_{link} = \frac{F_{pad} + F_0}{1 - \mu_p} \text{ (release)}

    Exact in the quasi-static limit: while the pad sticks the linkage's *force* is held, where
    a stuck pad holds its *travel*; the two differ only while the booster or the damping are
    still moving the linkage.

    Parameters
    ----------
    F_pad : array_like
        Force on the pad at each time, from rest [N]
    F_0 : float
        Coulomb friction at the pad [N]
    mu_p : float
        Friction per newton of pedal force [-], below 1

    Returns
    -------
    numpy.ndarray
        Force on the linkage [N], never below 0

    Examples
    --------
    >>> np.round(force_through_friction([0.0, 5.0, 110.0, 110.0, 100.0, 0.0], 5.0, 0.0), 9).tolist()
    [0.0, 0.0, 105.0, 105.0, 105.0, 5.0]
    """
    x = np.asarray(F_pad, dtype=float).tolist()
    out = [0.0] * len(x)
    y = 0.0
    for n, x_n in enumerate(x):
        applied = (x_n - F_0) / (1.0 + mu_p)
        released = (x_n + F_0) / (1.0 - mu_p)
        if applied > y:
            y = applied
        elif released < y:
            y = released
        y = max(y, 0.0)
        out[n] = y
    return np.array(out)
