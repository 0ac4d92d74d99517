"""Results equal the CLI's to the last bit: the same files, the same JSON."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import vinsect


def read(p: Path) -> bytes:
    return p.read_bytes()


@pytest.mark.parametrize("preset", ["paper-point-to-point", "paper-tracking"])
def test_run_save_writes_the_cli_files_byte_for_byte(cli, tmp_path, preset):
    cli("run", "--preset", preset, "--out", tmp_path / "cli")
    run = vinsect.run(preset=preset)
    run.save(tmp_path / "py")
    for name in ("trajectory.csv", "summary.json", "scenario.toml"):
        assert read(tmp_path / "py" / name) == read(tmp_path / "cli" / name), name
    assert run.summary == json.loads((tmp_path / "cli" / "summary.json").read_text())
    # The arrays are the CSV's columns, value for value.
    data = np.genfromtxt(tmp_path / "cli" / "trajectory.csv", delimiter=",", names=True)
    assert len(run) == len(data) == run.summary["steps"]
    for name in data.dtype.names:
        expected = data[name].astype(bool) if name == "saturated" else data[name]
        assert np.array_equal(run.trajectory[name], expected), name


def test_the_default_run_is_the_cli_default(cli, tmp_path):
    cli("run", "--out", tmp_path / "cli", "--duration", "0.5")
    vinsect.run(duration=0.5).save(tmp_path / "py")
    for name in ("trajectory.csv", "summary.json", "scenario.toml"):
        assert read(tmp_path / "py" / name) == read(tmp_path / "cli" / name), name


def test_a_scenario_file_run_with_overrides_is_the_cli_run_of_the_edited_file(cli, tmp_path, root):
    src = root / "scenarios" / "melanogaster.toml"
    edited = tmp_path / "edited.toml"
    edited.write_text(src.read_text() + "\n[aero]\nn_span = 24\n")
    cli("run", edited, "--out", tmp_path / "cli", "--duration", "1")
    vinsect.run(src, duration=1, **{"aero.n_span": 24}).save(tmp_path / "py")
    for name in ("trajectory.csv", "summary.json", "scenario.toml"):
        assert read(tmp_path / "py" / name) == read(tmp_path / "cli" / name), name


def test_a_diverging_flight_saves_the_cli_partial_files(cli, tmp_path):
    text = '[sim]\ndt_s = 0.5\nduration_s = 100\nintegrator = "semi-implicit-euler"\n[control]\nq_diag = [1e8, 1.0, 1e8, 1.0]\n'
    (tmp_path / "div.toml").write_text(text)
    p = cli("run", tmp_path / "div.toml", "--out", tmp_path / "cli", check=False)
    assert p.returncode == 3
    with pytest.raises(vinsect.ModelError, match="diverged") as e:
        vinsect.run(text)
    assert e.value.run is not None and len(e.value.run) > 0
    e.value.run.save(tmp_path / "py")
    for name in ("trajectory.partial.csv", "summary.partial.json"):
        assert read(tmp_path / "py" / name) == read(tmp_path / "cli" / name), name
    assert not (tmp_path / "py" / "trajectory.csv").exists()


def test_a_saved_run_replaces_the_folders_set_as_a_whole(cli, tmp_path):
    """`Run.save` publishes one set as `vinsect run --out` does: saved over a resolved CLI
    run with substeps, the folder shows the saved run's files only (the CLI's substeps are
    gone, not left beside a flight they are not of), through the set's links; a diverged
    run saved next keeps the complete run's files beside its partial ones; and the CLI then
    writes the folder again."""
    out = tmp_path / "out"
    cli("run", "--mode", "resolved", "--every-substep", "--duration", "0.03", "--out", out)
    assert (out / "trajectory_substeps.csv").exists()
    run = vinsect.run(duration=0.2)
    run.save(out)
    cli("run", "--duration", "0.2", "--out", tmp_path / "cli")
    for name in ("trajectory.csv", "summary.json", "scenario.toml"):
        assert (out / name).is_symlink(), name
        assert read(out / name) == read(tmp_path / "cli" / name), name
    assert not (out / "trajectory_substeps.csv").exists()
    assert len(list((out / ".vinsect" / "sets").iterdir())) == 1
    text = '[sim]\ndt_s = 0.5\nduration_s = 100\nintegrator = "semi-implicit-euler"\n[control]\nq_diag = [1e8, 1.0, 1e8, 1.0]\n'
    with pytest.raises(vinsect.ModelError) as e:
        vinsect.run(text)
    e.value.run.save(out)
    assert (out / "trajectory.partial.csv").exists() and (out / "summary.partial.json").exists()
    for name in ("trajectory.csv", "summary.json", "scenario.toml"):
        assert read(out / name) == read(tmp_path / "cli" / name), name
    cli("run", "--duration", "0.1", "--out", out)
    assert not (out / "trajectory.partial.csv").exists()
    assert json.loads((out / "summary.json").read_text())["duration_s"] == 0.1


CONDITIONS = [
    (0.0, 96.84, 0.0, 0.0),
    (20.0, 110.0, 0.8, 0.1),
    (-35.5, 45.0, -0.3, 0.7),
    (89.0, 170.0, 1.5, -2.0),
]


@pytest.mark.parametrize("kernel", ["fast", "scalar"])
def test_forces_equal_the_cli(cli, tmp_path, kernel):
    cfg = tmp_path / "k.toml"
    cfg.write_text(f'[aero]\nkernel = "{kernel}"\n')
    th, ph, vx, vy = (np.array(c) for c in zip(*CONDITIONS))
    p, h = vinsect.forces(th, ph, vx, vy, config=cfg)
    for i, (t, f, x, y) in enumerate(CONDITIONS):
        out = cli.json("forces", "--theta-deg", t, "--phi-deg", f, "--vx", x, "--vy", y, "--config", cfg, "--json")
        assert (p[i], h[i]) == (out["p_n"], out["h_n"])
        assert vinsect.forces(t, f, x, y, config=cfg) == (out["p_n"], out["h_n"])


def test_hover_equals_the_cli(cli, root):
    for config in [None, root / "scenarios" / "melanogaster.toml"]:
        args = ["hover", "--json"] + ([] if config is None else ["--config", config])
        out = cli.json(*args)
        d = vinsect.hover(config)
        assert set(d) == set(out)
        for k, v in out.items():
            if k == "closed_loop_eigenvalues":
                assert np.array_equal(d[k], np.array([complex(re, im) for re, im in v]))
            elif isinstance(v, list):
                assert np.array_equal(d[k], np.array(v)), k
            else:
                assert d[k] == v, k


def test_care_equals_the_cli(cli, tmp_path):
    rng = np.random.default_rng(7)
    n, m = 6, 2
    # Short decimals: the CLI's JSON reader (serde_json without `float_roundtrip`) may read
    # a 17-digit decimal one unit in the last place off; these it reads exactly.
    a = np.round(rng.normal(size=(n, n)), 3)
    b = np.round(rng.normal(size=(n, m)), 3)
    q = np.eye(n)
    r = np.eye(m) * 0.5
    (tmp_path / "sys.json").write_text(json.dumps({"a": a.tolist(), "b": b.tolist(), "q": q.tolist(), "r": r.tolist()}))
    out = cli.json("care", "--input", tmp_path / "sys.json", "--json")
    sol = vinsect.care(a, b, q, r)
    assert np.array_equal(sol["p"], np.array(out["p"]))
    assert np.array_equal(sol["k"], np.array(out["k"]))
    assert sol["residual"] == out["residual"]
    assert sol["newton_steps"] == out["newton_steps"]
    assert np.array_equal(sol["closed_loop_eigenvalues"], np.array([complex(*z) for z in out["closed_loop_eigenvalues"]]))


SWEEP = """preset = "paper-point-to-point"
set.sim.duration_s = 0.3
[[param]]
path = "insect.mass_kg"
values = [1.5e-6, 1e-3]
[[param]]
path = "control.q_diag"
values = [[1, 1, 1, 1], [10, 10, 1, 1]]
"""


def test_sweep_equals_the_cli(cli, tmp_path):
    (tmp_path / "s.toml").write_text(SWEEP)
    cli("sweep", tmp_path / "s.toml", "--out", tmp_path / "cli", "--jobs", "2")
    for spec in [tmp_path / "s.toml", SWEEP]:
        for jobs in [1, 2]:
            res = vinsect.sweep(spec, jobs=jobs)
            assert res.csv == (tmp_path / "cli" / "sweep.csv").read_text()
            assert res.toml == (tmp_path / "cli" / "sweep.toml").read_text()
    res.save(tmp_path / "py")
    for name in ("sweep.csv", "sweep.toml"):
        assert read(tmp_path / "py" / name) == read(tmp_path / "cli" / name), name


def test_presets_and_defaults_are_the_cli_ones(cli):
    listed = [line.split()[0] for line in cli("presets").stdout.splitlines()]
    assert list(vinsect.presets()) == listed
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+
    defaults = tomllib.loads(cli("config", "--defaults").stdout)
    mine = vinsect.default_config()
    defaults["sim"].pop("duration_s")  # written out in the commented file, key-dependent
    assert mine == defaults


def test_a_measured_beat_file_is_read_as_the_cli_reads_it(cli, tmp_path):
    """`wing.kinematics.table_file`, relative to the scenario file, in runs and sweeps."""
    sc = tmp_path / "sc"
    sc.mkdir()
    rows = ["tau_over_period,stroke_deg,feathering_deg"]
    for j in range(65):
        u = j / 64
        rows.append(f"{u!r},{80 * math.sin(2 * math.pi * u)!r},{55 * math.cos(2 * math.pi * u)!r}")
    (sc / "beat.csv").write_text("\n".join(rows) + "\n")
    scenario = sc / "s.toml"
    scenario.write_text('[wing.kinematics]\nkind = "table"\ntable_file = "beat.csv"\n[sim]\nduration_s = 0.1\n')
    cli("run", scenario, "--out", tmp_path / "cli")
    vinsect.run(scenario).save(tmp_path / "py")
    for name in ("trajectory.csv", "summary.json", "scenario.toml"):
        assert read(tmp_path / "py" / name) == read(tmp_path / "cli" / name), name
    (sc / "w.toml").write_text('base = "s.toml"\n[[param]]\npath = "insect.mass_kg"\nvalues = [2e-6]\n')
    table = vinsect.sweep(sc / "w.toml").table
    assert list(table["status"]) == ["ok"]
