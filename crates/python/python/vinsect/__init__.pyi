"""Typed API of vinsect (the package's public names, with units).

Units: SI everywhere (m, s, kg, N), but angles in degrees where a name ends in ``_deg``.
A configuration (``config``) is a path (``str`` or ``os.PathLike``), TOML text (a ``str``
containing a newline or an ``=``) or a nested dict in the scenario schema
(``default_config()``, docs/model.md §7).
"""

import os
from typing import Any, Mapping, Optional, Tuple, TypedDict, Union, overload

import numpy as np
import numpy.typing as npt

ConfigLike = Union[str, os.PathLike[str], Mapping[str, Any]]
"""A scenario file's path, its TOML text, or its tables as a nested dict."""

SweepLike = Union[str, os.PathLike[str], Mapping[str, Any]]
"""A sweep file's path, its TOML text, or its tables as a nested dict (docs/sweeps.md)."""

Float64Array = npt.NDArray[np.float64]
ArrayLike = npt.ArrayLike

__version__: str
"""The version of vinsect (that of the CLI built from the same source)."""

git_revision: str
"""The git revision the extension was built from ("unknown" outside a git checkout)."""

class VinsectError(Exception):
    """Base class of vinsect's own exceptions."""

class ConfigError(VinsectError, ValueError):
    """Invalid input: a configuration value, key, file or argument (the CLI's exit code 2)."""

    key: Optional[str]
    """The dotted key (``"insect.mass_kg"``) or argument name the message names, or None."""

    def __init__(self, message: str, key: Optional[str] = None) -> None: ...

class ModelError(VinsectError, RuntimeError):
    """No hover trim within the limits, no stabilising gain, or a diverging flight (the
    CLI's exit code 3)."""

    run: Optional[Run]
    """The partial run of a flight that failed part-way, else None."""

    def __init__(self, message: str, run: Optional[Run] = None) -> None: ...

class Trajectory(TypedDict):
    """One 1-D array per column of ``trajectory.csv``, one entry per step."""

    t_s: Float64Array
    """Time at the start of the step (s)."""
    x_m: Float64Array
    """Horizontal position (m), +x forward."""
    y_m: Float64Array
    """Vertical position (m), +y up."""
    vx_m_s: Float64Array
    """Horizontal velocity (m/s)."""
    vy_m_s: Float64Array
    """Vertical velocity (m/s)."""
    theta_deg: Float64Array
    """Applied (clamped) stroke angle θ (degrees)."""
    phi_deg: Float64Array
    """Applied (clamped) stroke amplitude φ (degrees)."""
    p_n: Float64Array
    """Per-wing horizontal force P (N), with the added-mass term."""
    h_n: Float64Array
    """Per-wing vertical force H (N), with the added-mass term."""
    target_x_m: Float64Array
    """Target x (m)."""
    target_y_m: Float64Array
    """Target y (m)."""
    saturated: npt.NDArray[np.bool_]
    """Whether an input limit acted in the step."""

class Substeps(TypedDict):
    """One 1-D float64 array per column of ``trajectory_substeps.csv``, one entry per
    integrator step of a resolved flight (N_τ per wing beat, docs/model.md §9.2)."""

    t_s: Float64Array
    """Time at the start of the integrator step (s)."""
    x_m: Float64Array
    """Horizontal position (m) at its start."""
    y_m: Float64Array
    """Vertical position (m) at its start."""
    vx_m_s: Float64Array
    """Horizontal velocity (m/s) at its start."""
    vy_m_s: Float64Array
    """Vertical velocity (m/s) at its start."""
    p_n: Float64Array
    """Per-wing instantaneous horizontal force P (N), with the added-mass term."""
    h_n: Float64Array
    """Per-wing instantaneous vertical force H (N), with the added-mass term."""
    phi_w_deg: Float64Array
    """Flapping angle φ_w (degrees)."""
    alpha_prime_deg: Float64Array
    """Feathering angle α' (degrees)."""

class Run:
    """A flight, as ``vinsect run`` flies and writes it."""

    @property
    def trajectory(self) -> Trajectory:
        """The trajectory: 1-D arrays named as the columns of ``trajectory.csv`` (in
        resolved mode one entry per wing beat)."""
    @property
    def substeps(self) -> Optional[Substeps]:
        """With ``sim.every_substep = True`` (resolved mode): 1-D arrays named as the
        columns of ``trajectory_substeps.csv``, one entry per integrator step; else None."""
    @property
    def summary(self) -> dict[str, Any]:
        """``summary.json`` as a dict (equal to ``json.load`` of the CLI's file)."""
    @property
    def config(self) -> dict[str, Any]:
        """The resolved configuration (``scenario.toml``) as a nested dict."""
    def __len__(self) -> int:
        """Number of steps flown."""
    def to_pandas(self) -> Any:
        """The trajectory as a ``pandas.DataFrame`` (needs pandas)."""
    def save(self, dir: Union[str, os.PathLike[str]]) -> None:
        """Writes ``trajectory.csv``, ``summary.json`` and ``scenario.toml`` (and with
        ``sim.every_substep``, ``trajectory_substeps.csv``) into ``dir``, byte for byte
        those of ``vinsect run --out DIR`` and as one set, as the CLI publishes them (all
        replaced at once under the folder's lock; a failed flight's run writes the
        ``.partial`` files beside the last complete run's). A folder holding another
        command's outputs (a sweep's, an envelope's, a wing-beat trace's) is refused:
        ``ConfigError`` with ``key == "dir"``."""

class SweepResult:
    """The rows of a sweep, one per grid point, in grid order."""

    @property
    def table(self) -> dict[str, npt.NDArray[Any]]:
        """The columns of ``sweep.csv``: ``index`` (int64), the swept paths (int64,
        float64 or object), ``status`` (object: "ok"/"error"), the metrics
        ``settle_time_s``, ``final_distance_m``, ``max_deviation_m``, ``rms_deviation_m``
        (s, m), ``phi_bar_deg``, ``theta_bar_deg``, ``peak_theta_deg``, ``peak_phi_deg``
        (degrees), ``saturated_steps``, ``steps`` (float64, NaN where the cell is empty),
        in a sweep of flights with gusts or kicks also ``peak_excursion_m`` and
        ``recovery_time_s``, and ``error`` (object: str or None)."""
    @property
    def csv(self) -> str:
        """The text of ``sweep.csv``, byte for byte that of ``vinsect sweep``."""
    @property
    def toml(self) -> str:
        """The text of the resolved ``sweep.toml``."""
    def __len__(self) -> int:
        """Number of grid points."""
    def to_pandas(self) -> Any:
        """The table as a ``pandas.DataFrame`` (needs pandas)."""
    def save(self, dir: Union[str, os.PathLike[str]]) -> None:
        """Writes ``sweep.csv`` and ``sweep.toml`` into ``dir`` under the folder's lock, as
        ``vinsect sweep --out DIR``; a folder holding another command's outputs is
        refused (``ConfigError``, ``key == "dir"``)."""

def run(
    config: Optional[ConfigLike] = None,
    *,
    preset: Optional[str] = None,
    duration: Optional[float] = None,
    **overrides: Any,
) -> Run:
    """Flies a scenario as ``vinsect run``: ``config`` or ``preset`` (neither: the paper's
    point-to-point flight), ``duration`` (s) overriding ``sim.duration_s``, and dotted-key
    overrides ``**{"insect.mass_kg": 1.5e-6}`` (or ``insect__mass_kg=1.5e-6``).

    Releases the GIL during the flight; Ctrl-C raises KeyboardInterrupt. Raises
    ConfigError or ModelError (``run`` holds a diverged flight's steps)."""

@overload
def forces(
    theta_deg: float,
    phi_deg: float,
    vx: float = 0.0,
    vy: float = 0.0,
    config: Optional[ConfigLike] = None,
) -> Tuple[float, float]: ...
@overload
def forces(
    theta_deg: ArrayLike,
    phi_deg: ArrayLike,
    vx: ArrayLike = 0.0,
    vy: ArrayLike = 0.0,
    config: Optional[ConfigLike] = None,
) -> Tuple[Union[float, Float64Array], Union[float, Float64Array]]:
    """Cycle-averaged force of one wing ``(p_n, h_n)`` (N; +x forward, +y up) at stroke
    angle ``theta_deg`` and amplitude ``phi_deg`` (degrees) and body velocity ``vx``,
    ``vy`` (m/s), as ``vinsect forces``. Arrays broadcast; results are float64 arrays of
    the broadcast shape (floats for numbers), in one call with the GIL released; Ctrl-C
    raises KeyboardInterrupt. Raises ConfigError for a value outside θ in [−180, 180]°, φ in [0, 360]°, v within ±1000 m/s
    (naming the argument and the index), or a bad configuration."""

class HoverDesign(TypedDict):
    """The hover design, as ``vinsect hover --json``."""

    theta_bar_deg: float
    """Trim stroke angle θ̄ (degrees)."""
    phi_bar_deg: float
    """Trim stroke amplitude φ̄ (degrees)."""
    lift_residual_n: float
    """2H − mg at the trim (N)."""
    a: Float64Array
    """A (4×4) for X = (y, ẏ, x, ẋ) in m, m/s."""
    b: Float64Array
    """B (4×2) for U = (θ̃, φ̃) in rad."""
    k: Float64Array
    """The LQR gain K (2×4), U = −K X."""
    p: Float64Array
    """The CARE solution P (4×4)."""
    q: Float64Array
    """State weight Q (4×4)."""
    r: Float64Array
    """Input weight R (2×2)."""
    closed_loop_eigenvalues: npt.NDArray[np.complex128]
    """Eigenvalues of A − BK (1/s)."""
    care_residual: float
    """Relative residual of the CARE."""

def hover(config: Optional[ConfigLike] = None) -> HoverDesign:
    """Hover trim, linearisation and LQR gain of a configuration (None: the defaults), as
    ``vinsect hover --json``. Raises ConfigError or ModelError."""

class FlightTrim(TypedDict, total=False):
    """The trim at a flight velocity and its linear model, as ``vinsect trim --json``."""

    theta_bar_deg: float
    """Trim stroke-plane angle θ̄ (degrees)."""
    phi_bar_deg: float
    """Trim stroke amplitude φ̄ (degrees)."""
    residual_n: Float64Array
    """Residual (x, y) of 2F_wing − F_body + (0, −mg) at the trim (N), shape (2,)."""
    velocity_m_s: Float64Array
    """The air-relative velocity (ū, w̄) (m/s), shape (2,)."""
    a: Float64Array
    """A (4×4) for X = (y, ẏ − w̄, x, ẋ − ū) (m, m/s)."""
    b: Float64Array
    """B (4×2) for U = (θ̃, φ̃) (rad)."""
    k: Float64Array
    """LQR gain K (2×4), U = −K X."""
    p: Float64Array
    """CARE solution P (4×4)."""
    q: Float64Array
    """State weight Q (4×4)."""
    r: Float64Array
    """Input weight R (2×2)."""
    closed_loop_eigenvalues: npt.NDArray[np.complex128]
    """Eigenvalues of A − BK (1/s)."""
    care_residual: float
    """Relative residual of the CARE."""
    feasible: bool
    """Always True (no trim raises ModelError), as in the CLI's JSON."""
    wings_overlap: bool
    """φ̄ > 90°: real wings would sweep past each other."""
    linearization: str
    """``control.linearization``: exact, central or richardson."""
    continuation_steps: int
    """Steps of the continuation from hover."""
    force_evaluations: int
    """Cycle-averaged force evaluations of the trim."""
    jacobian_evaluations: int
    """Jacobian evaluations of the trim."""
    k_lqi: Float64Array
    """With ``control.integral``: the LQI gain (2×6)."""
    closed_loop_eigenvalues_lqi: npt.NDArray[np.complex128]
    """With ``control.integral``: the eigenvalues of the LQI loop (1/s)."""

def trim(vx: float = 0.0, vy: float = 0.0, config: Optional[ConfigLike] = None) -> FlightTrim:
    """Trim at the steady air-relative velocity (vx, vy) (m/s, forward and up), continued
    from hover, with the linear model and LQR gain there, as ``vinsect trim --json``.
    Releases the GIL. Raises ConfigError (velocity beyond ±100 m/s, bad configuration) or
    ModelError (the branch of trims ends before the velocity; no stabilising gain)."""

class WingbeatSamples(TypedDict):
    """One 1-D float64 array per column of ``wingbeat.csv``, one entry per instant."""

    tau_over_period: Float64Array
    """Beat-local time τ/T."""
    phi_w_deg: Float64Array
    """Flapping angle φ_w (degrees)."""
    alpha_deg: Float64Array
    """The paper's angle of attack α = α' + 90° (eq. 2; degrees)."""
    alpha_effective_deg: Float64Array
    """Effective angle of attack, the dynamic-pressure-weighted mean over the strips
    (degrees; NaN where no strip moves)."""
    p_n: Float64Array
    """Horizontal force P of one wing (N): lift + drag + added mass."""
    h_n: Float64Array
    """Vertical force H of one wing (N): lift + drag + added mass."""
    p_added_mass_n: Float64Array
    """Horizontal added-mass force (N)."""
    h_added_mass_n: Float64Array
    """Vertical added-mass force (N)."""

class LiftDrag(TypedDict):
    """The dynamic-pressure force of each instant split into lift and drag (N)."""

    p_lift_n: Float64Array
    h_lift_n: Float64Array
    p_drag_n: Float64Array
    h_drag_n: Float64Array

class Wingbeat(TypedDict, total=False):
    """One wing beat of one wing, as ``vinsect wingbeat --json`` (lists as arrays)."""

    theta_deg: float
    phi_deg: float
    vx_m_s: float
    vy_m_s: float
    period_s: float
    """Wing-beat period T (s)."""
    n_tau: int
    """Number of midpoint samples N_τ."""
    body_acceleration: str
    samples: WingbeatSamples
    """The N_τ midpoint instants (j + ½)T/N_τ of the cycle average."""
    lift_drag: LiftDrag
    mean_p_n: float
    """Mean P over the midpoint samples (N): ``forces`` at the same condition."""
    mean_h_n: float
    """Mean H over the midpoint samples (N)."""
    stroke_reversals_over_period: Float64Array
    """The stroke reversals (φ̇_w = 0) as τ/T."""
    resampled: WingbeatSamples
    """With ``samples=N``: the instants (i + ½)T/N."""
    resampled_lift_drag: LiftDrag

def wingbeat(
    theta_deg: float,
    phi_deg: float,
    vx: float = 0.0,
    vy: float = 0.0,
    config: Optional[ConfigLike] = None,
    *,
    samples: Optional[int] = None,
) -> Wingbeat:
    """The instantaneous force of one wing over one beat at stroke angle ``theta_deg``,
    amplitude ``phi_deg`` (degrees) and body velocity (vx, vy) (m/s), with zero body
    acceleration, as ``vinsect wingbeat --json`` (docs/model.md §3, §9.2). Raises
    ConfigError (an argument outside the ranges of ``forces``: θ in [−180, 180]°, φ in [0, 360]°, v within ±1000 m/s; ``samples`` outside [1, 10⁶], a bad
    configuration)."""

class EnvelopeResult:
    """The trims of a grid of velocities, one row per point (vx outer, vy inner)."""

    @property
    def table(self) -> dict[str, npt.NDArray[Any]]:
        """The columns of ``envelope.csv``: every numeric column float64 (NaN where the
        cell is empty; velocities m/s, angles degrees or rad as named, A and B entries in
        1/s and m/s²/rad, eigenvalue real parts 1/s, residuals N) and ``reason`` (object:
        why a point has no trim or no gain, else "")."""
    @property
    def csv(self) -> str:
        """The text of ``envelope.csv``, byte for byte that of ``vinsect envelope``."""
    @property
    def toml(self) -> str:
        """The ``scenario.toml`` written beside it (the grid as ``control.schedule_vx``,
        ``schedule_vy``)."""
    def __len__(self) -> int:
        """Number of grid points."""
    def to_pandas(self) -> Any:
        """The table as a ``pandas.DataFrame`` (needs pandas)."""
    def save(self, dir: Union[str, os.PathLike[str]]) -> None:
        """Writes ``envelope.csv`` and ``scenario.toml`` into ``dir``, a folder that
        ``control.envelope_file`` can name for ``gain = "scheduled"``; a folder holding
        another command's outputs is refused (``ConfigError``, ``key == "dir"``)."""

def envelope(
    config: Optional[ConfigLike] = None,
    *,
    vx: Union[str, Tuple[float, float, int], None] = None,
    vy: Union[str, Tuple[float, float, int], None] = None,
    jobs: Optional[int] = None,
) -> EnvelopeResult:
    """Trims and linearises on the grid ``vx`` × ``vy`` of air-relative velocities
    ("FROM:TO:N" in m/s as the CLI's flags, or (from, to, n); defaults "0:2:41" and
    "-1:1.5:21") in parallel on ``jobs`` threads, as ``vinsect envelope``. Releases the
    GIL; Ctrl-C raises KeyboardInterrupt once the trims in progress end. Raises
    ConfigError for a bad axis, ``jobs`` or configuration."""

class CareSolution(TypedDict):
    """The stabilising solution of a CARE, as ``vinsect care --json``."""

    p: Float64Array
    """P (n×n), symmetric positive semidefinite."""
    k: Float64Array
    """K = R⁻¹BᵀP (m×n)."""
    residual: float
    """‖AᵀP + PA + Q − PBR⁻¹BᵀP‖_F / max(1, ‖P‖_F)."""
    closed_loop_eigenvalues: npt.NDArray[np.complex128]
    """Eigenvalues of A − BK, sorted by real then imaginary part."""
    newton_steps: int
    """Newton–Kleinman refinement steps taken."""

def care(a: ArrayLike, b: ArrayLike, q: ArrayLike, r: ArrayLike) -> CareSolution:
    """Solves AᵀP + PA + Q − PBR⁻¹BᵀP = 0 for 2-D real arrays A (n×n), B (n×m), Q (n×n),
    R (m×m), as ``vinsect care``. Raises ConfigError (malformed; ``key`` names the matrix)
    or ModelError (no stabilising solution)."""

def sweep(spec: SweepLike, jobs: Optional[int] = None) -> SweepResult:
    """Flies every point of a sweep's grid in parallel on ``jobs`` threads (default: all
    cores), as ``vinsect sweep``. Releases the GIL; Ctrl-C raises KeyboardInterrupt after
    the flights in progress. Raises ConfigError for an invalid sweep or grid point."""

def presets() -> dict[str, str]:
    """The embedded scenario presets, {name: description}, the default first."""

def default_config() -> dict[str, Any]:
    """The default configuration as a nested dict (every key of the schema with its
    default; key-dependent optional keys absent)."""
