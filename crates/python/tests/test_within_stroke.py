"""The within-stroke mode from Python (docs/model.md §9.2): `vinsect.wingbeat` is
`vinsect wingbeat --json` with arrays, and a resolved run's `substeps` are the CLI's
`trajectory_substeps.csv`."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vinsect
from vinsect import ConfigError

HEADER = "tau_over_period,phi_w_deg,alpha_deg,alpha_effective_deg,p_n,h_n,p_added_mass_n,h_added_mass_n".split(",")
SUBSTEPS = "t_s,x_m,y_m,vx_m_s,vy_m_s,p_n,h_n,phi_w_deg,alpha_prime_deg".split(",")


def same(a, b) -> bool:
    """Equal to the bit, NaN (JSON null) matching NaN."""
    a = np.asarray(a, dtype=float)
    b = np.asarray([math.nan if x is None else x for x in b], dtype=float)
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


@pytest.mark.parametrize(
    "args, kwargs",
    [
        ((0.0, 96.84), {}),
        ((12.5, 110.0, 0.6, -0.2), {"samples": 37}),
    ],
)
def test_wingbeat_is_the_cli_json(cli, args, kwargs):
    flags = ["--theta-deg", args[0], "--phi-deg", args[1]]
    if len(args) > 2:
        flags += ["--vx", args[2], "--vy", args[3]]
    if "samples" in kwargs:
        flags += ["--samples", kwargs["samples"]]
    expected = cli.json("wingbeat", *flags, "--json")
    got = vinsect.wingbeat(*args, **kwargs)
    assert set(got) == set(expected)
    for key in ("theta_deg", "phi_deg", "vx_m_s", "vy_m_s", "period_s", "n_tau", "mean_p_n", "mean_h_n", "body_acceleration"):
        assert got[key] == expected[key], key
    assert same(got["stroke_reversals_over_period"], expected["stroke_reversals_over_period"])
    pairs = [("samples", HEADER), ("lift_drag", ["p_lift_n", "h_lift_n", "p_drag_n", "h_drag_n"])]
    if "samples" in kwargs:
        pairs += [("resampled", HEADER), ("resampled_lift_drag", ["p_lift_n", "h_lift_n", "p_drag_n", "h_drag_n"])]
    for table, columns in pairs:
        assert list(got[table]) == columns, table
        for c in columns:
            column = got[table][c]
            assert column.dtype == np.float64 and column.ndim == 1, (table, c)
            assert same(column, [row[c] for row in expected[table]]), (table, c)
    assert len(got["samples"]["p_n"]) == got["n_tau"]
    if "samples" in kwargs:
        assert len(got["resampled"]["p_n"]) == kwargs["samples"]


def test_the_wingbeat_mean_is_the_cycle_averaged_force():
    config = {"aero": {"n_tau": 48}}
    for theta, phi, vx, vy in [(0.0, 96.84, 0.0, 0.0), (20.0, 110.0, 0.8, 0.1), (-15.0, 80.0, -0.3, 0.4)]:
        w = vinsect.wingbeat(theta, phi, vx, vy, config)
        p, h = vinsect.forces(theta, phi, vx, vy, config)
        assert w["n_tau"] == 48
        scale = math.hypot(float(p), float(h))
        assert abs(w["mean_p_n"] - float(p)) <= 1e-12 * scale
        assert abs(w["mean_h_n"] - float(h)) <= 1e-12 * scale
        assert abs(np.mean(w["samples"]["p_n"]) - w["mean_p_n"]) <= 1e-14 * scale


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"samples": 0}, "samples"),
        ({"samples": -3}, "samples"),
        ({"samples": 1_000_001}, "samples"),
        ({"theta_deg": math.nan}, "theta_deg"),
        ({"phi_deg": math.inf}, "phi_deg"),
        ({"vx": math.nan}, "vx"),
        ({"config": {"aero": {"n_tau": 0}}}, "aero.n_tau"),
    ],
)
def test_wingbeat_bad_input_raises_naming_the_argument(kwargs, key):
    args = {"theta_deg": 0.0, "phi_deg": 96.84, **kwargs}
    with pytest.raises(ConfigError) as e:
        vinsect.wingbeat(**args)
    assert e.value.key == key


def test_wingbeat_wrong_types_raise():
    with pytest.raises(TypeError):
        vinsect.wingbeat("zero", 96.84)
    with pytest.raises(TypeError):
        vinsect.wingbeat(0.0, 96.84, samples=2.5)


def test_a_resolved_run_saves_the_cli_substeps_byte_for_byte(cli, tmp_path):
    cli("run", "--mode", "resolved", "--every-substep", "--duration", "0.03", "--out", tmp_path / "cli")
    run = vinsect.run(duration=0.03, **{"sim.mode": "resolved", "sim.every_substep": True})
    run.save(tmp_path / "py")
    for name in ("trajectory.csv", "trajectory_substeps.csv", "summary.json", "scenario.toml"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    data = np.genfromtxt(tmp_path / "cli" / "trajectory_substeps.csv", delimiter=",", names=True)
    subs = run.substeps
    assert list(subs) == SUBSTEPS
    assert len(data) == len(run) * run.config["aero"]["n_tau"] > run.config["aero"]["n_tau"]
    for name in SUBSTEPS:
        assert subs[name].dtype == np.float64 and subs[name].shape == (len(data),), name
        assert np.array_equal(subs[name], data[name]), name
    # The beats' records are the substeps' first states.
    n_tau = run.config["aero"]["n_tau"]
    assert np.array_equal(run.trajectory["x_m"], subs["x_m"][::n_tau])


def test_substeps_only_with_every_substep():
    assert vinsect.run(duration=0.1).substeps is None
    assert vinsect.run(duration=0.02, **{"sim.mode": "resolved"}).substeps is None
