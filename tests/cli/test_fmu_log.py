"""The FMUs' own log reaches the user: a pythonfmu FMU whose step raises fails the run with its
Python exception in the one-line error (not "fmi2 status 4"), and --log shows the FMUs'
messages on stderr as they come, each with its instance; --log off turns their logging off."""
import subprocess
import sys
import textwrap

import pytest

from helpers import cli

BOOM = textwrap.dedent('''
    from pythonfmu import Fmi2Causality, Fmi2Slave, Real


    class Boom(Fmi2Slave):
        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            self.y = 0.0
            self.register_variable(Real("y", causality=Fmi2Causality.output))

        def do_step(self, current_time, step_size):
            if current_time >= 2e-4:
                raise ZeroDivisionError("the controller divided by zero")
            self.y = current_time
            return True
''')


@pytest.fixture(scope="module")
def boom(tmp_path_factory):
    pytest.importorskip("pythonfmu")
    folder = tmp_path_factory.mktemp("boom")
    (folder / "Boom.py").write_text(BOOM)
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(folder / "Boom.py"), "-d", str(folder)],
                   check=True, capture_output=True, cwd=folder)
    return folder / "Boom.fmu"


def test_a_python_exception_in_an_fmu_is_the_runs_error_in_one_line(boom, tmp_path):
    p = cli("run", str(boom), "--stop-time", "1e-3", "--out", str(tmp_path / "r.csv"), "--quiet")
    assert p.returncode == 1
    error = [line for line in p.stderr.splitlines() if line.startswith("wriggle: error:")]
    assert len(error) == 1 and "boom failed at t = 0.0002 s" in error[0]
    assert "ZeroDivisionError('the controller divided by zero')" in error[0] and "fmi2 status" not in error[0]


def test_log_shows_the_messages_as_they_come_and_off_turns_them_off(boom, tmp_path):
    loud = cli("run", str(boom), "--stop-time", "1e-3", "--out", str(tmp_path / "a.csv"), "--quiet", "--log", "all")
    shown = [line for line in loud.stderr.splitlines() if line.startswith("[boom] ")]
    assert shown and any(line.startswith("[boom] FATAL") for line in shown)
    quiet = cli("run", str(boom), "--stop-time", "1e-3", "--out", str(tmp_path / "b.csv"), "--quiet", "--log", "off")
    assert quiet.returncode == 1 and not [line for line in quiet.stderr.splitlines() if line.startswith("[boom]")]
    assert "fmi2 status 4" in quiet.stderr  # with the FMU's logging off there are no words of its own


def test_an_unknown_log_level_is_refused_naming_the_levels():
    from wriggle.orchestrator import CosimError, Master
    from wriggle.systems import shipped

    with pytest.raises(CosimError, match="unknown log level 'loud'; choose one of off, error, warning, all"):
        Master(shipped("kinematics"), log="loud")
