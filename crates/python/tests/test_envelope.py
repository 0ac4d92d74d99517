"""vinsect.trim and vinsect.envelope: the CLI's `trim --json` and `envelope` to the last bit,
physical consistency of the trims, and their errors."""

from __future__ import annotations

import json
import threading

import numpy as np
import pytest

import vinsect

MATRICES = ("a", "b", "k", "p", "q", "r")


def test_trim_equals_the_cli_trim_json(cli):
    want = cli.json("trim", "--vx", "0.5", "--vy", "0.2", "--json")
    got = vinsect.trim(0.5, 0.2)
    assert set(got) == set(want)
    for key in MATRICES:
        assert got[key].dtype == np.float64 and np.array_equal(got[key], np.array(want[key])), key
    for key in ("theta_bar_deg", "phi_bar_deg", "care_residual", "wings_overlap", "linearization",
                "continuation_steps", "force_evaluations", "jacobian_evaluations", "feasible"):
        assert got[key] == want[key], key
    assert np.array_equal(got["residual_n"], want["residual_n"])
    assert np.array_equal(got["velocity_m_s"], [0.5, 0.2])
    ev = np.array([complex(re, im) for re, im in want["closed_loop_eigenvalues"]])
    assert got["closed_loop_eigenvalues"].dtype == np.complex128
    assert np.array_equal(got["closed_loop_eigenvalues"], ev)


def weight() -> float:
    c = vinsect.default_config()
    return c["insect"]["mass_kg"] * c["insect"]["gravity_m_s2"]


def test_the_trim_at_rest_is_the_hover_trim_and_balances_the_weight():
    t, h = vinsect.trim(0.0, 0.0), vinsect.hover()
    assert t["theta_bar_deg"] == pytest.approx(h["theta_bar_deg"], abs=1e-9)
    assert t["phi_bar_deg"] == pytest.approx(h["phi_bar_deg"], abs=1e-9)
    assert np.all(np.abs(t["residual_n"]) < 1e-9 * weight())


def test_a_forward_trim_balances_weight_and_body_drag_with_the_wings_force():
    fast = vinsect.trim(1.0, 0.0)
    assert np.all(fast["closed_loop_eigenvalues"].real < 0)
    # The mean force of both wings at the trim (evaluated by vinsect.forces at the same
    # air speed) carries the weight and pushes forward against the body drag.
    p, h = vinsect.forces(fast["theta_bar_deg"], fast["phi_bar_deg"], vx=1.0, vy=0.0)
    assert 2 * h == pytest.approx(weight(), rel=1e-6)
    assert p > 0
    assert fast["theta_bar_deg"] != pytest.approx(vinsect.hover()["theta_bar_deg"], abs=1.0)


def test_the_integral_action_gain_is_there_with_integral_control():
    t = vinsect.trim(0.3, 0.0, {"control": {"integral": True}})
    assert t["k_lqi"].shape == (2, 6)
    assert np.all(t["closed_loop_eigenvalues_lqi"].real < 0)
    assert "k_lqi" not in vinsect.trim(0.3, 0.0)


def test_no_trim_far_beyond_the_branch_is_a_model_error_naming_the_speed_reached(cli):
    p = cli("trim", "--vx", "5", "--json", check=False)
    assert p.returncode == 3
    with pytest.raises(vinsect.ModelError, match=r"no trim at v = \(5, 0\) m/s") as e:
        vinsect.trim(5.0, 0.0)
    assert "ends at" in str(e.value)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), 1e3])
def test_bad_velocities_are_config_errors_naming_the_argument(bad):
    with pytest.raises(vinsect.ConfigError, match="vy") as e:
        vinsect.trim(0.0, bad)
    assert e.value.key == "vy"


def test_trim_rejects_wrong_types():
    with pytest.raises(TypeError):
        vinsect.trim("fast")


def test_envelope_equals_the_cli_envelope_csv(cli, tmp_path):
    cli("envelope", "--vx", "0:2.5:6", "--vy", "-0.5:0.5:3", "--out", tmp_path / "cli", "--jobs", "2")
    env = vinsect.envelope(vx="0:2.5:6", vy=(-0.5, 0.5, 3), jobs=2)
    assert env.csv == (tmp_path / "cli" / "envelope.csv").read_text()
    assert env.toml == (tmp_path / "cli" / "scenario.toml").read_text()
    assert len(env) == 18
    t = env.table
    assert list(t) == env.csv.splitlines()[0].split(",")
    assert all(t[k].shape == (18,) for k in t)
    assert t["vx_m_s"].dtype == np.float64 and t["reason"].dtype == object
    # vx outer, vy inner; the points beyond the branch (2.5 m/s) have no trim and a reason.
    assert np.array_equal(t["vx_m_s"][:3], [0, 0, 0]) and np.array_equal(t["vy_m_s"][:3], [-0.5, 0, 0.5])
    infeasible = t["feasible"] == 0
    assert infeasible.any() and (~infeasible).any()
    assert np.all(np.isnan(t["theta_bar_deg"][infeasible]))
    assert all(r for r in t["reason"][infeasible])
    # A trimmed point is the trim of vinsect.trim at that velocity.
    i = 4  # (0.5, 0.0)
    one = vinsect.trim(t["vx_m_s"][i], t["vy_m_s"][i])
    assert t["theta_bar_deg"][i] == one["theta_bar_deg"] and t["phi_bar_deg"][i] == one["phi_bar_deg"]


def test_the_results_do_not_depend_on_the_threads():
    assert vinsect.envelope(vx="0:1:3", vy="0:0:1", jobs=1).csv == vinsect.envelope(
        vx="0:1:3", vy="0:0:1", jobs=2
    ).csv


def test_a_saved_envelope_schedules_the_gains_of_a_flight(cli, tmp_path):
    env = vinsect.envelope(vx="0:1:3", vy="-0.5:0.5:3")
    env.save(tmp_path / "env")
    assert (tmp_path / "env" / "envelope.csv").read_text() == env.csv
    cfg = tmp_path / "scheduled.toml"
    cfg.write_text('[control]\ngain = "scheduled"\nenvelope_file = "env/envelope.csv"\n')
    from_file = vinsect.run(cfg, duration=2.0)
    # The same grid computed in the process gives the same flight: the file was read.
    inline = vinsect.run(
        '[control]\ngain = "scheduled"\n'
        "schedule_vx = { from = 0.0, to = 1.0, steps = 3 }\n"
        "schedule_vy = { from = -0.5, to = 0.5, steps = 3 }\n",
        duration=2.0,
    )
    for name in ("x_m", "y_m", "theta_deg", "phi_deg"):
        assert np.array_equal(from_file.trajectory[name], inline.trajectory[name]), name
    # and the CLI reads the folder alike.
    cli("run", cfg, "--duration", "2", "--out", tmp_path / "cli")
    from_file.save(tmp_path / "py")
    assert (tmp_path / "py" / "trajectory.csv").read_bytes() == (tmp_path / "cli" / "trajectory.csv").read_bytes()
    # A sweep over the scheduled scenario reads the envelope for each flight, as the CLI's.
    spec = tmp_path / "w.toml"
    spec.write_text('base = "scheduled.toml"\n[set]\n"sim.duration_s" = 0.5\n[[param]]\npath = "insect.mass_kg"\nvalues = [2e-6, 2.2e-6]\n')
    swept = vinsect.sweep(spec)
    assert list(swept.table["status"]) == ["ok", "error"]
    assert "insect.mass_kg" in swept.table["error"][1]
    cli("sweep", spec, "--out", tmp_path / "clisweep", "--jobs", "1")
    assert (tmp_path / "clisweep" / "sweep.csv").read_text() == swept.csv
    # A missing file is an OSError naming it, not a silent recomputation.
    (tmp_path / "env" / "envelope.csv").unlink()
    with pytest.raises(FileNotFoundError, match="envelope.csv"):
        vinsect.run(cfg, duration=2.0)


@pytest.mark.parametrize(
    "kwargs, key",
    [({"vx": "0:1"}, "vx"), ({"vy": (1.0, 0.0, 1)}, "vy"), ({"vx": 3.0}, "vx"), ({"jobs": 0}, "jobs")],
)
def test_bad_envelope_arguments_are_config_errors(kwargs, key):
    with pytest.raises(vinsect.ConfigError) as e:
        vinsect.envelope(**kwargs)
    assert e.value.key == key and key in str(e.value)


def test_envelopes_run_in_two_threads_at_once():
    out: dict[int, str] = {}

    def work(i: int) -> None:
        out[i] = vinsect.envelope(vx="0:1:2", vy="0:0:1", jobs=1).csv

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out[0] == out[1] and out[0].count("\n") == 3
