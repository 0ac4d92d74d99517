"""Every exception class with its message; bad inputs raise, never crash."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import vinsect
from vinsect import ConfigError, ModelError, VinsectError


def test_the_classes():
    assert issubclass(ConfigError, VinsectError) and issubclass(ConfigError, ValueError)
    assert issubclass(ModelError, VinsectError) and issubclass(ModelError, RuntimeError)
    e = ConfigError("x", key="insect.mass_kg")
    assert str(e) == "x" and e.key == "insect.mass_kg"
    assert ModelError("y").run is None


@pytest.mark.parametrize(
    "kwargs, key, message",
    [
        ({"config": {"insect": {"mass_kg": -1e-6}}}, "insect.mass_kg", "invalid value for `insect.mass_kg`: -1e-6 (accepted: a number in [1e-12, 1000000.0] kg)"),
        ({"config": {"insect": {"mass": 1e-6}}}, "insect.mass", "unknown field `mass`"),
        ({"config": {"aero": {"kernel": "fastest"}}}, "aero.kernel", "unknown variant `fastest`"),
        ({"config": {"insect": {"mass_kg": "heavy"}}}, "insect.mass_kg", "invalid type: string"),
        ({"config": "[insect]\nmass_kg = 0\n"}, "insect.mass_kg", "invalid value for `insect.mass_kg`: 0.0"),
        ({"config": "[insect\nmass_kg = 1\n"}, None, "invalid TOML at line 1"),
        ({"preset": "paper"}, "preset", 'invalid value for `preset`: "paper" (accepted: one of ["paper-point-to-point"'),
        ({"config": {}, "preset": "paper-tracking"}, "preset", "not both"),
        ({"duration": math.nan}, "duration", "invalid value for `duration`: NaN"),
        ({"duration": -1.0}, "duration", "invalid value for `duration`: -1.0"),
        ({"insect__mass": 1e-6}, "insect.mass", "unknown config path `insect.mass`"),
        ({"insect": 1e-6}, "insect", "a key inside a section is needed"),
        ({"insect__mass_kg": "heavy"}, "insect.mass_kg", 'invalid value heavy for `insect.mass_kg`: invalid type: string "heavy", expected f64'),
        ({"control__q_diag": [1, 1, 1]}, "control.q_diag", "invalid value [1, 1, 1] for `control.q_diag`"),
        ({"insect__mass_kg": -1.0}, "insect.mass_kg", "invalid value for `insect.mass_kg`: -1.0"),
        ({"insect__mass_kg": None}, "insect.mass_kg", "None (TOML has no null"),
        ({"insect__mass_kg": 1e-6, "insect.mass_kg": 2e-6}, "insect.mass_kg", "given twice"),
        ({"sim__dt_s": 1e-9}, "sim.dt_s", "invalid value for `sim.dt_s`: 1e-9 (accepted: a number in [1e-6, 1.0] s)"),
        ({"insect__mass_kg": 10**30}, "insect.mass_kg", "does not fit in a 64-bit integer"),
    ],
)
def test_config_errors_name_the_key(kwargs, key, message):
    with pytest.raises(ConfigError) as e:
        vinsect.run(**kwargs)
    assert message in str(e.value)
    assert e.value.key == key


def test_a_config_file_error_names_the_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[wing]\nfrequency_hz = -202.0\n")
    with pytest.raises(ConfigError, match=r"bad\.toml: invalid value for `wing\.frequency_hz`") as e:
        vinsect.run(p)
    assert e.value.key == "wing.frequency_hz"
    with pytest.raises(FileNotFoundError, match="missing.toml"):
        vinsect.run(tmp_path / "missing.toml")
    with pytest.raises(FileNotFoundError):
        vinsect.hover("missing.toml")


def test_model_errors():
    with pytest.raises(ModelError, match="hover") as e:
        vinsect.run(insect__mass_kg=1e-3, duration=0.1)
    assert e.value.run is None
    with pytest.raises(ModelError):
        vinsect.hover({"insect": {"mass_kg": 1e-3}})
    # A mode that B cannot reach and that is unstable: no stabilising solution.
    with pytest.raises(ModelError) as e:
        vinsect.care(np.eye(2), [[1.0], [0.0]], np.eye(2), [[1.0]])
    assert str(e.value)


def test_a_diverging_flight_raises_with_its_partial_run():
    text = '[sim]\ndt_s = 0.5\nduration_s = 100\nintegrator = "semi-implicit-euler"\n[control]\nq_diag = [1e8, 1.0, 1e8, 1.0]\n'
    with pytest.raises(ModelError, match=r"the flight diverged: non-finite state at step \d+ \(t = .* s\); the \d+ steps before it") as e:
        vinsect.run(text)
    r = e.value.run
    assert isinstance(r, vinsect.Run) and "diverged" in r.summary["error"]
    assert len(r.trajectory["t_s"]) == len(r) > 0


@pytest.mark.parametrize(
    "a, b, q, r, key, message",
    [
        ([[1.0, 2.0]], [[1.0]], [[1.0]], [[1.0]], "a", "A is not square"),
        (np.eye(2), [[1.0], [0.0]], np.eye(2), [[1.0, 2.0], [3.0, 4.0]], "r", "R is 2×2 but B has 1 columns"),
        (np.eye(2), [[1.0]], np.eye(2), [[1.0]], "b", "A and B have different row counts: 2 vs 1"),
        (np.eye(2), [[1.0], [0.0]], np.eye(3), [[1.0]], "q", "Q is 3×3 but A is 2×2"),
        (np.eye(2), [[1.0], [0.0]], [[1.0, 0.0], [5.0, 1.0]], [[1.0]], "q", "Q is not symmetric"),
        (np.eye(2), [[1.0], [0.0]], np.eye(2), [[-1.0]], "r", "R is not symmetric positive definite"),
        (np.eye(2), [[1.0], [math.nan]], np.eye(2), [[1.0]], "b", "B has a non-finite entry NaN"),
        ([1.0, 2.0], [[1.0]], [[1.0]], [[1.0]], "a", "must be a 2-D array"),
        ([[1.0], [1.0, 2.0]], [[1.0]], [[1.0]], [[1.0]], "a", "not a rectangular array"),
    ],
)
def test_care_input_errors(a, b, q, r, key, message):
    with pytest.raises(ConfigError) as e:
        vinsect.care(a, b, q, r)
    assert message in str(e.value)
    assert e.value.key == key


@pytest.mark.parametrize(
    "args, kwargs, cls, message",
    [
        (("a", 1.0), {}, TypeError, "`theta_deg` must be a real number"),
        ((None, 1.0), {}, TypeError, "`theta_deg`"),
        ((1.0, [1.0, "x"]), {}, TypeError, "`phi_deg`"),
        ((1.0, 1.0), {"vx": 1 + 2j}, TypeError, "`vx`"),
        ((1.0, 1.0), {"vy": [0.0, math.nan]}, ConfigError, "invalid value for `vy` at index 1: nan"),
        (([[0.0, math.inf]], 1.0), {}, ConfigError, "invalid value for `theta_deg` at index (0, 1): inf"),
        (([0.0, 1.0, 2.0], [1.0, 2.0]), {}, ConfigError, "do not broadcast"),
        ((0.0, 90.0), {"config": 5}, TypeError, "`config` must be a path, a TOML string or a dict, not int"),
        ((0.0, 90.0), {"config": {"aero": {"n_tau": 63}}}, ConfigError, "`aero.n_tau`"),
    ],
)
def test_bad_force_arguments_raise(args, kwargs, cls, message):
    with pytest.raises(cls) as e:
        vinsect.forces(*args, **kwargs)
    assert message in str(e.value)


def test_the_native_forces_check_their_arguments_too():
    from vinsect import _vinsect

    ok = np.zeros(2)
    with pytest.raises(ConfigError, match="`phi_deg` has 3 values"):
        _vinsect._forces(ok, np.zeros(3), ok, ok)
    with pytest.raises(ConfigError, match="invalid value for `vx` at index 0: NaN"):
        _vinsect._forces(ok, ok, np.array([math.nan, 0.0]), ok)
    with pytest.raises(TypeError):
        _vinsect._forces(np.zeros(2, dtype=np.int64), ok, ok, ok)
    with pytest.raises(TypeError):
        _vinsect._forces(np.zeros((2, 1)), ok, ok, ok)


@pytest.mark.parametrize(
    "call, cls, message",
    [
        (lambda: vinsect.run(42), TypeError, "`config` must be a path"),
        (lambda: vinsect.run(b"[insect]"), TypeError, "not bytes"),
        (lambda: vinsect.run({"insect": {"mass_kg": object()}}), TypeError, "invalid value at `insect.mass_kg`"),
        (lambda: vinsect.run({"insect": {1: 2}}), TypeError, "keys of a config dict are strings"),
        (lambda: vinsect.run({"insect": None}), ConfigError, "None"),
        (lambda: vinsect.run({"insect": [1, 2]}), ConfigError, "expected a table"),
        (lambda: vinsect.forces(0.0, [90.0, 1e308]), ConfigError, "invalid value for `phi_deg` at index 1: 1e308 (accepted: a number in [0, 360] degrees)"),
        (lambda: vinsect.forces(0.0, 96.8, vx=1e300), ConfigError, "`vx`"),
        (lambda: vinsect.wingbeat(0.0, 1e308), ConfigError, "invalid value for `phi_deg`: 1e308"),
        (lambda: vinsect.wingbeat(0.0, 96.8, vy=-2e3), ConfigError, "`vy`"),
        (lambda: vinsect.run(duration="long"), TypeError, "real number"),
        (lambda: vinsect.run(preset=3), TypeError, "str"),
        (lambda: vinsect.run({"insect": {"mass_kg": math.nan}}), ConfigError, "insect.mass_kg"),
        (lambda: vinsect.hover(3.0), TypeError, "`config`"),
        (lambda: vinsect.care("a", 1, 1, 1), TypeError, "`a`"),
        (lambda: vinsect.sweep(3), TypeError, "`spec`"),
        (lambda: vinsect.sweep("preset = 'paper-point-to-point'\n", jobs=0), ConfigError, "`jobs`"),
        (lambda: vinsect.sweep("preset = 'paper-point-to-point'\n", jobs=-1), ConfigError, "invalid value for `jobs`: -1 (accepted: 1 to 256"),
        (lambda: vinsect.sweep("preset = 'paper-point-to-point'\n", jobs=True), TypeError, "`jobs` must be an int, not bool"),
        (lambda: vinsect.sweep("preset = 'paper-point-to-point'\n", jobs=2.0), TypeError, "`jobs` must be an int, not float"),
        (lambda: vinsect.envelope(vx="0:1:3", vy="0:0:1", jobs=10**30), ConfigError, "invalid value for `jobs`: 1000000000000000000000000000000"),
        (lambda: vinsect.wingbeat(0.0, 96.8, samples=True), TypeError, "`samples` must be an int, not bool"),
        (lambda: vinsect.wingbeat(0.0, 96.8, samples=-(10**30)), ConfigError, "invalid value for `samples`: -1000000000000000000000000000000 (accepted: a whole number in [1, 1000000])"),
        (lambda: vinsect.wingbeat(0.0, 96.8, samples=0), ConfigError, "`samples`: 0"),
        (lambda: vinsect.sweep("preset = 'paper-point-to-point'\n", jobs=100000), ConfigError, "1 to 256"),
        (lambda: vinsect.envelope(vx="0:1:3", vy="0:0:1", jobs=10**11), ConfigError, "invalid value for `jobs`: 100000000000"),
        (lambda: vinsect.envelope(vx=(-1.0, 1.0, 10001), vy=(-1.0, 1.0, 10001)), ConfigError, "`vx and vy`"),
        (lambda: vinsect.envelope(vx=[0, 1, 3]), ConfigError, "invalid value for `vx`: [0, 1, 3] (accepted: a string"),
        (lambda: vinsect.envelope(vy=(0.0, 1.0, -3)), ConfigError, "invalid value for `vy`: (0.0, 1.0, -3)"),
        (lambda: vinsect.sweep("preset = 'paper-point-to-point'\n"), ConfigError, "at least one [[param]]"),
        (lambda: vinsect.sweep({"preset": "nope", "param": [{"path": "insect.mass_kg", "values": [1e-6]}]}), ConfigError, "`preset`"),
        (lambda: vinsect.sweep({"preset": "paper-point-to-point", "param": [{"path": "insect.mas", "values": [1e-6]}]}), ConfigError, "unknown config path `insect.mas`"),
        (lambda: vinsect.sweep({"preset": "paper-point-to-point", "param": [{"path": "insect.mass_kg", "values": [1e-6, -1.0]}]}), ConfigError, "grid point 1 (insect.mass_kg = -1.0): invalid value for `insect.mass_kg`"),
        (lambda: vinsect.sweep({"preset": "paper-point-to-point", "params": []}), ConfigError, "unknown field `params`"),
    ],
)
def test_bad_inputs_raise(call, cls, message):
    with pytest.raises(cls) as e:
        call()
    assert message in str(e.value)


def test_sweep_errors_name_the_key():
    with pytest.raises(ConfigError) as e:
        vinsect.sweep({"preset": "paper-point-to-point", "param": [{"path": "insect.mass_kg", "values": [1e-6, -1.0]}]})
    assert e.value.key == "insect.mass_kg"
    with pytest.raises(ConfigError) as e:
        vinsect.sweep({"preset": "paper-point-to-point", "param": [{"path": "wing.chord", "values": [1e-3]}]})
    assert e.value.key == "wing.chord"


def test_a_failed_flight_in_a_sweep_is_a_row():
    res = vinsect.sweep({"preset": "paper-point-to-point", "set": {"sim": {"duration_s": 0.1}},
                         "param": [{"path": "insect.mass_kg", "values": [2e-6, 1e-3]}]})
    t = res.table
    assert list(t["status"]) == ["ok", "error"]
    assert t["error"][0] is None and "hover" in t["error"][1]
    assert math.isnan(t["settle_time_s"][1]) and math.isnan(t["phi_bar_deg"][1])


def test_a_hover_amplitude_above_90_degrees_warns_as_the_cli():
    with pytest.warns(UserWarning, match=r"phi_bar = 96\.84 deg exceeds 90 deg"):
        vinsect.run(duration=0.1)


def test_a_failed_save_leaves_the_earlier_files_whole(tmp_path):
    # A folder where summary.json goes: refused before any file is replaced, and no
    # temporary file is left.
    (tmp_path / "summary.json").mkdir()
    (tmp_path / "trajectory.csv").write_text("OLD")
    r = vinsect.run(duration=0.05)
    with pytest.raises(OSError, match="summary.json: it is a folder"):
        r.save(tmp_path)
    assert (tmp_path / "trajectory.csv").read_text() == "OLD"
    # The folder's bookkeeping (its lock, no set) is all that was added.
    assert sorted(p.name for p in tmp_path.iterdir()) == [".vinsect", "summary.json", "trajectory.csv"]
    assert list((tmp_path / ".vinsect" / "sets").iterdir()) == []


def test_a_folder_of_another_kind_of_output_is_refused(cli, tmp_path):
    """As `vinsect run --out`: a run is not saved over a sweep's or an envelope's files, nor
    a sweep's over a run's (ConfigError naming `dir`), and the folder is left as it was."""
    sweep_dir = tmp_path / "sweep"
    sweep_dir.mkdir()
    (sweep_dir / "sweep.csv").write_text("OLD")
    run = vinsect.run(duration=0.05)
    with pytest.raises(ConfigError, match=r"holds the outputs of `vinsect sweep` \(sweep\.csv\)") as e:
        run.save(sweep_dir)
    assert e.value.key == "dir"
    assert sorted(p.name for p in sweep_dir.iterdir()) == ["sweep.csv"]
    run_dir = tmp_path / "run"
    cli("run", "--duration", "0.05", "--out", run_dir)
    before = {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()}
    envelope = vinsect.envelope(vx="0:0:1", vy="0:0:1")
    with pytest.raises(ConfigError, match=r"holds the outputs of `vinsect run`") as e:
        envelope.save(run_dir)
    assert e.value.key == "dir"
    assert {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()} == before


def test_threads_save_into_one_folder(tmp_path):
    import threading

    r = vinsect.run(duration=0.05)
    errors = []

    def save():
        try:
            for _ in range(20):
                r.save(tmp_path)
        except OSError as e:  # pragma: no cover - the failure this test looks for
            errors.append(e)

    threads = [threading.Thread(target=save) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_a_configuration_that_never_ends_is_refused_by_its_size(tmp_path):
    for call in (lambda: vinsect.run(Path("/dev/zero")), lambda: vinsect.sweep(Path("/dev/zero"))):
        with pytest.raises(ConfigError, match="64 MiB") as e:
            call()
        assert "/dev/zero" in str(e.value)
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * (65 << 20))
    with pytest.raises(ConfigError, match=r"65\.0 MiB is more than a configuration may hold"):
        vinsect.hover(config=big)


def test_numpy_integers_are_ints():
    """An integer argument accepts what has `__index__` (numpy's integers), as Python does."""
    trace = vinsect.wingbeat(0.0, 96.84, samples=np.int64(8))
    assert len(trace["resampled"]["tau_over_period"]) == 8
    assert vinsect.envelope(vx="0:1:2", vy="0:0:1", jobs=np.int32(1)).csv == vinsect.envelope(
        vx="0:1:2", vy="0:0:1", jobs=2
    ).csv


def test_an_empty_folder_name_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for result in (vinsect.run(duration=0.05), vinsect.envelope(vx="0:0:1", vy="0:0:1")):
        with pytest.raises(OSError, match="the folder name is empty"):
            result.save("")
    assert list(tmp_path.iterdir()) == []
