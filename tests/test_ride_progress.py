"""Progress of a ride's time integration: reported while solving, and the solution unchanged by it."""

import re

import numpy as np

from mbs import cli, models, solver


def _ride(**kw):
    return models.get("wheel-loader-5dof").ride("cosine-bump", duration_s=2.0, **kw)


def test_progress_reports_while_solving_and_changes_nothing():
    plain = _ride()
    calls = []
    with solver.reporting_progress(lambda t, end, wall: calls.append((t, end, wall)), every_s=0.0):
        watched = _ride()
    # every_s = 0: a report before every step of the 2 s ride at the model's step
    steps = plain.time_s.size - 1
    assert len(calls) == steps
    t = np.array([c[0] for c in calls])
    assert np.all(np.diff(t) > 0) and t[-1] == plain.time_s[-1] and all(c[1] == 2.0 for c in calls)
    assert all(c[2] >= 0 for c in calls)
    np.testing.assert_array_equal(watched.time_s, plain.time_s)
    for name, x in plain.channels.items():
        np.testing.assert_array_equal(watched.channels[name], x, err_msg=name)


def test_progress_hook_is_gone_after_the_solve():
    calls = []
    with solver.reporting_progress(lambda *a: calls.append(a), every_s=0.0):
        _ride()
    n = len(calls)
    _ride()
    assert len(calls) == n > 0


def test_cli_progress_lines_only_when_asked_or_on_a_terminal(tmp_path, capsys):
    assert cli.main(["ride", "wheel-loader-5dof", "--duration", "2", "--out", str(tmp_path / "a")]) == 0
    assert "simulated" not in capsys.readouterr().err          # stderr is not a terminal here
    assert cli.main(["ride", "wheel-loader-5dof", "--duration", "2", "--out", str(tmp_path / "b"), "--json",
                     "--progress", "--progress-every", "0"]) == 0
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert lines[0].startswith("mbs ride: building wheel-loader-5dof on cosine-bump")
    pattern = re.compile(r"mbs ride: (\d+\.\d) of 2 s simulated, [\d.e+]+ x real time(, about \d+ s left)?$")
    progress = [ln for ln in lines[1:]]
    assert progress and all(pattern.match(ln) for ln in progress), progress
    assert cap.out.lstrip().startswith("{")                     # --json output stays clean on stdout
    assert (tmp_path / "a" / "signals.csv").read_bytes() == (tmp_path / "b" / "signals.csv").read_bytes()


def test_a_models_own_pre_step_function_still_runs_and_is_restored():
    # the free-decay check records its coordinate with a pre-step function of its own
    m = models.get("wheel-loader-5dof")
    plain = m.free_decay([0])
    calls = []
    with solver.reporting_progress(lambda *a: calls.append(a), every_s=0.0):
        watched = m.free_decay([0])
    assert calls                                          # the report ran beside free_decay's own recorder
    assert watched[0].identified_frequency_hz == plain[0].identified_frequency_hz
    assert watched[0].identified_damping_ratio == plain[0].identified_damping_ratio
