"""vinsect: the free flight of a virtual fruit fly, from Python.

A *Drosophila* as a 2-D point mass with two flapping wings (quasi-steady blade-element
aerodynamics averaged over each wing beat, docs/model.md §3) steered by an optimal
regulator (LQR at the hover trim, §5) -- the same Rust code as the ``vinsect`` command
line, so every result equals the CLI's to the last bit.

Units: SI everywhere (m, s, kg, N), but angles in degrees where a name ends in ``_deg``.

>>> import vinsect
>>> run = vinsect.run(preset="paper-point-to-point")
>>> run.summary["settle_time_s"]                # doctest: +SKIP
>>> p, h = vinsect.forces(theta_deg=[0, 10], phi_deg=96.8)   # N per wing

The typed API with every unit is in ``__init__.pyi``. Errors are :class:`ConfigError`
(invalid input, naming the key) and :class:`ModelError` (the model cannot do it).
"""

from __future__ import annotations

from typing import Any, Optional, Tuple, Union

import numpy as np

from . import _vinsect
from ._errors import ConfigError, ModelError, VinsectError
from ._vinsect import (
    EnvelopeResult,
    Run,
    SweepResult,
    __version__,
    default_config,
    envelope,
    git_revision,
    hover,
    presets,
    run,
    sweep,
    trim,
    wingbeat,
)

__all__ = [
    "ConfigError",
    "EnvelopeResult",
    "ModelError",
    "Run",
    "SweepResult",
    "VinsectError",
    "__version__",
    "care",
    "default_config",
    "envelope",
    "forces",
    "git_revision",
    "hover",
    "presets",
    "run",
    "sweep",
    "trim",
    "wingbeat",
]


def _real_array(name: str, value: Any, finite: bool = True) -> np.ndarray:
    """``value`` as a float64 array, or TypeError / ConfigError naming ``name``; with
    ``finite``, NaN and infinities are errors too."""
    if value is None or isinstance(value, (str, bytes)):
        raise TypeError(
            f"`{name}` must be a real number or an array of real numbers, not {type(value).__name__}"
        )
    try:
        a = np.asarray(value)
    except ValueError as e:  # ragged nested lists
        raise ConfigError(f"`{name}` is not a rectangular array: {e}", key=name) from None
    if a.dtype.kind not in "iuf":
        raise TypeError(
            f"`{name}` must be a real number or an array of real numbers, "
            f"not {type(value).__name__} of dtype {a.dtype}"
        )
    a = a.astype(np.float64, copy=False)
    bad = ~np.isfinite(a)
    if finite and bad.any():
        at = tuple(int(i) for i in np.argwhere(bad)[0])
        where = f" at index {at if len(at) != 1 else at[0]}" if at else ""
        raise ConfigError(
            f"invalid value for `{name}`{where}: {a[at]} (accepted: a finite number)", key=name
        )
    return a


def forces(
    theta_deg: Any,
    phi_deg: Any,
    vx: Any = 0.0,
    vy: Any = 0.0,
    config: Any = None,
) -> Tuple[Union[float, np.ndarray], Union[float, np.ndarray]]:
    """Cycle-averaged aerodynamic force of one wing (N) with zero body acceleration
    (docs/model.md §3.4), as ``vinsect forces``: returns ``(p_n, h_n)``, the horizontal
    (+x forward) and vertical (+y up) components.

    ``theta_deg`` is the stroke angle θ (degrees, positive tilts the force toward +x),
    ``phi_deg`` the stroke amplitude φ (degrees), ``vx``, ``vy`` the body velocity (m/s).
    Each is a number or an array of numbers; arrays broadcast against each other (NumPy
    rules) and the results are float64 arrays of the broadcast shape, evaluated in one
    call with the GIL released (Ctrl-C raises KeyboardInterrupt). With numbers only, the
    results are floats.

    ``config`` (a path, TOML text or a dict; None: the defaults) gives the insect, wing,
    air and ``aero`` sections, including the kernel (``aero.kernel``).

    Raises TypeError for non-numbers and ConfigError for non-finite values, shapes that
    do not broadcast and invalid configurations.
    """
    args = {"theta_deg": theta_deg, "phi_deg": phi_deg, "vx": vx, "vy": vy}
    arrays = {name: _real_array(name, v) for name, v in args.items()}
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrays.values()))
    except ValueError:
        shapes = ", ".join(f"{n} {a.shape}" for n, a in arrays.items())
        raise ConfigError(f"the shapes of the arguments do not broadcast: {shapes}") from None
    flat = [np.ascontiguousarray(np.broadcast_to(a, shape)).ravel() for a in arrays.values()]
    p, h = _vinsect._forces(*flat, config)
    if shape == ():
        return float(p[0]), float(h[0])
    return p.reshape(shape), h.reshape(shape)


def _matrix(name: str, value: Any) -> np.ndarray:
    # Non-finite entries are left to the solver, whose message names the entry.
    a = _real_array(name, value, finite=False)
    if a.ndim != 2:
        raise ConfigError(
            f"`{name}` must be a 2-D array (a matrix), not of shape {a.shape}", key=name
        )
    return a


def care(a: Any, b: Any, q: Any, r: Any) -> dict:
    """Solves the continuous-time algebraic Riccati equation AᵀP + PA + Q − PBR⁻¹BᵀP = 0
    for its stabilising solution, as ``vinsect care`` (docs/lqr.md).

    ``a`` (n×n), ``b`` (n×m), ``q`` (n×n, symmetric positive semidefinite) and ``r``
    (m×m, symmetric positive definite) are 2-D arrays of real numbers (any real dtype;
    computed in float64). Returns a dict: ``p`` (n×n) and ``k`` (m×n, the gain of
    U = −K X) as float64 arrays, ``residual`` (the relative residual
    ‖AᵀP + PA + Q − PBR⁻¹BᵀP‖_F / max(1, ‖P‖_F)), ``closed_loop_eigenvalues`` (the
    eigenvalues of A − BK, complex128, sorted by real then imaginary part) and
    ``newton_steps``.

    Raises TypeError for non-numbers, ConfigError for a malformed problem (shapes,
    non-finite entries, Q or R not admissible; ``key`` names the matrix) and ModelError
    when no stabilising solution exists.
    """
    mats = [_matrix(n, x) for n, x in (("a", a), ("b", b), ("q", q), ("r", r))]
    return _vinsect._care(*mats)
