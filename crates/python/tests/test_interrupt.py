"""Ctrl-C stops a long flight, sweep, force evaluation or envelope with KeyboardInterrupt
(in a subprocess)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

# Each call would take well over the 120 s the test waits (≈ 15 min, 12 h, 12 min and
# 15 min on the machine it was written on), so a call that Ctrl-C does not stop fails the
# test rather than finishing and raising afterwards: 256 × 256 strip samples per force
# evaluation (the flight and the envelope), the scalar kernel (the forces).
HEAVY = "{'aero': {'n_span': 256, 'n_tau': 256}}"
LONG_FLIGHT = f"vinsect.run({HEAVY}, duration=2000.0)"
LONG_SWEEP = (
    "vinsect.sweep({'preset': 'paper-point-to-point', 'set': {'sim.duration_s': 200.0},"
    " 'param': [{'path': 'insect.mass_kg', 'range': {'from': 1.5e-6, 'to': 2.5e-6, 'steps': 10000}}]}, jobs=2)"
)
LONG_FORCES = "vinsect.forces(np.zeros(100_000), 96.84, config={'aero': {'kernel': 'scalar', 'n_span': 256, 'n_tau': 256}})"
LONG_ENVELOPE = f"vinsect.envelope({HEAVY}, vx='-1:1:150', vy='-1:1:150', jobs=2)"


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT")
@pytest.mark.parametrize(
    "code",
    [LONG_FLIGHT, LONG_SWEEP, LONG_FORCES, LONG_ENVELOPE],
    ids=["flight", "sweep", "forces", "envelope"],
)
def test_ctrl_c_raises_keyboard_interrupt(code):
    script = (
        # A process started in the background of a non-interactive shell ignores SIGINT;
        # Python then installs no handler. Install the default one, as in a terminal.
        "import signal, sys, vinsect\n"
        "import numpy as np\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "print('started', flush=True)\n"
        "try:\n"
        f"    {code}\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
        "    sys.exit(42)\n"
        "print('finished', flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.5)  # inside the flights by now
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        p.kill()
        raise AssertionError("Ctrl-C did not stop it")
    assert p.returncode == 42, (out, err)
    assert "interrupted" in out and "finished" not in out
