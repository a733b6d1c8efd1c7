"""The study runner: parallel runs, stored results with provenance, resume, failures, Dask executor."""

import json
import re
import sys
import time

import numpy as np
import pytest

import mbs
import study_cases
from mbs import provenance
from mbs.studies.runner import (Case, Study, StudyError, load_study, make_id, run_studies, run_study,
                                source_fingerprint)

FN = "study_cases:square"


def deep_equal(a, b) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.dtype == b.dtype
                and a.shape == b.shape and np.array_equal(a, b, equal_nan=a.dtype.kind == "f"))
    if isinstance(a, dict):
        return isinstance(b, dict) and list(a) == list(b) and all(deep_equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return isinstance(b, list) and len(a) == len(b) and all(deep_equal(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and np.isnan(a):
        return isinstance(b, float) and np.isnan(b)
    return a == b and type(a) is type(b) or (type(a) is np.float64 and type(b) is float and a == b)


def toy_cases(log_dir, xs=(-1, 0, 1, 2, 3, 4), **extra):
    return [Case(f"x{x}", FN, {"x": x, "log_dir": str(log_dir), **extra}) for x in xs]


def calls(log_dir) -> int:
    return len(list(log_dir.iterdir()))


@pytest.fixture
def log_dir(tmp_path):
    d = tmp_path / "calls"
    d.mkdir()
    return d


def test_results_equal_a_serial_loop_and_load_back_equal(tmp_path, log_dir):
    cases = toy_cases(log_dir)
    serial = {c.id: study_cases.square(**c.kwargs) for c in cases}
    fresh = run_study("toy", cases, tmp_path / "runs", workers=2, progress=False)
    assert list(fresh) == [c.id for c in cases]
    assert all(deep_equal(serial[i], fresh[i]) for i in serial)
    loaded = run_study("toy", cases, tmp_path / "runs", workers=2, progress=False)
    assert all(deep_equal(fresh[i], loaded[i]) for i in fresh)
    assert isinstance(loaded["x2"]["nested"]["list"][3][0], np.ndarray)
    assert loaded["x2"]["ints"].dtype == fresh["x2"]["ints"].dtype
    assert all(deep_equal(fresh[i], r) for i, r in load_study("toy", tmp_path / "runs").items())
    d = tmp_path / "runs" / "toy" / "x2"
    assert sorted(p.name for p in d.iterdir()) == ["provenance.json", "result.json", "result.npz"]
    # in this process (one worker) gives the same
    inproc = run_study("toy1", cases, tmp_path / "runs", workers=1, progress=False)
    assert all(deep_equal(fresh[i], inproc[i]) for i in fresh)


def test_resume_skips_finished_cases_and_a_changed_kwarg_reruns_only_that_case(tmp_path, log_dir, capsys):
    out = tmp_path / "runs"
    cases = toy_cases(log_dir)
    run_study("toy", cases, out, workers=2)
    assert calls(log_dir) == len(cases)
    err = capsys.readouterr().err
    assert f"[{len(cases)}/{len(cases)}] toy " in err and " s\n" in err

    run_study("toy", cases, out, workers=2)
    assert calls(log_dir) == len(cases)
    assert capsys.readouterr().err.count("(cached)") == len(cases)

    changed = [Case(c.id, c.fn, {**c.kwargs, "x": 20}) if c.id == "x2" else c for c in cases]
    res = run_study("toy", changed, out, workers=2)
    assert calls(log_dir) == len(cases) + 1
    assert res["x2"]["y"] == 400 and res["x3"]["y"] == 9
    prov = json.loads((out / "toy" / "x2" / "provenance.json").read_text())
    old, new = ({c.id: c for c in cs}["x2"] for cs in (cases, changed))
    assert prov["hash"] == new.hash != old.hash and prov["kwargs"]["x"] == 20
    assert capsys.readouterr().err.count("(cached)") == len(cases) - 1

    run_study("toy", changed, out, workers=2, resume=False, progress=False)
    assert calls(log_dir) == 2 * len(cases) + 1
    assert capsys.readouterr().err == ""


def test_a_failing_case_leaves_the_others_saved_and_raises_naming_it(tmp_path, log_dir):
    out = tmp_path / "runs"
    cases = [Case(c.id, c.fn, {**c.kwargs, "fail": c.id == "x1"}) for c in toy_cases(log_dir)]
    with pytest.raises(StudyError) as info:
        run_study("toy", cases, out, workers=2, progress=False)
    msg = str(info.value)
    assert "1 of 6 cases failed: x1" in msg and "was told to fail" in msg and "Traceback" in msg
    assert isinstance(info.value.__cause__, ValueError)
    assert list(info.value.failed) == ["x1"] and len(info.value.results) == 5
    names = sorted(p.name for p in (out / "toy").iterdir())
    assert names == sorted(["study.json"] + [c.id for c in cases if c.id != "x1"])   # no partial dirs
    study = json.loads((out / "toy" / "study.json").read_text())
    assert study["cases"]["x1"]["status"] == "failed" and not study["complete"]
    n = calls(log_dir)
    fixed = [Case(c.id, c.fn, {**c.kwargs, "fail": False}) for c in cases]
    fixed = [c if c.id == "x1" else cases[i] for i, c in enumerate(fixed)]
    res = run_study("toy", fixed, out, workers=2, progress=False)
    assert calls(log_dir) == n + 1 and len(res) == 6
    assert json.loads((out / "toy" / "study.json").read_text())["complete"]


def test_a_result_that_cannot_be_stored_fails_its_case_clearly(tmp_path):
    with pytest.raises(StudyError, match=r"(?s)failed: bad.*result of case 'bad'\['obj'\]: object cannot be stored"):
        run_study("toy", [Case("bad", "study_cases:bad_result")], tmp_path, progress=False)


def test_provenance_records_commit_version_kwargs_hash_time_and_worker(tmp_path, log_dir):
    cases = toy_cases(log_dir, xs=(1, 2))
    run_study("toy", cases, tmp_path, workers=2, progress=False)
    prov = json.loads((tmp_path / "toy" / "x2" / "provenance.json").read_text())
    assert prov["git_commit"] == provenance.git_commit()
    assert prov["version"] == mbs.__version__ and prov["package"] == "tractor-ride"
    assert prov["exudyn"] and prov["numpy"] == np.__version__
    assert prov["fn"] == FN and prov["kwargs"] == cases[1].kwargs and prov["hash"] == cases[1].hash
    assert prov["study"] == "toy" and prov["case_id"] == "x2"
    assert prov["wall_time_s"] >= 0 and prov["worker"]["executor"] == "local-processes"
    assert prov["worker"]["pid"] != prov["client"]["pid"] and prov["worker"]["host"]


def test_workers_run_one_blas_thread(tmp_path):
    res = run_study("threads", [Case(f"t{i}", "study_cases:blas_threads", {"i": i}) for i in range(2)],
                    tmp_path, workers=2, progress=False)
    assert all(r == {"max_threads": 1, "omp_env": "1"} for r in res.values())


def test_case_hash_and_validation():
    a = Case("a", FN, {"x": 1, "d": {"p": 1.5, "q": [1, 2]}})
    b = Case("a", study_cases.square, {"d": {"q": (1, 2), "p": 1.5}, "x": np.int64(1)})
    assert a.hash == b.hash and a == b and b.fn == FN and b.kwargs["d"]["q"] == [1, 2]
    assert type(b.kwargs["x"]) is int
    assert Case("a", FN, {"x": 1.0}).hash != a.hash != Case("a", "study_cases:double", a.kwargs).hash
    assert len({a, b}) == 1
    with pytest.raises(TypeError, match=r"kwargs\['x'\]: a numpy array"):
        Case("a", FN, {"x": np.zeros(2)})
    with pytest.raises(TypeError, match=r"kwargs\['x'\]\[0\]: set is not a JSON value"):
        Case("a", FN, {"x": [{1}]})
    with pytest.raises(TypeError, match="keys must be str"):
        Case("a", FN, {"x": {1: 2}})
    with pytest.raises(ValueError, match="case id"):
        Case("a/b", FN)
    with pytest.raises(ValueError, match="module level"):
        Case("a", lambda: 1)
    with pytest.raises(ValueError, match="module:function"):
        Case("a", "study_cases.square")
    with pytest.raises(ValueError, match="unique"):
        run_study("s", [a, a], "unused", progress=False)
    with pytest.raises(ValueError, match="cannot import the case function 'study_cases:nope'"):
        run_study("s", [Case("a", "study_cases:nope")], "unused", progress=False)
    assert make_id("D", 15.0, "a b", 2, "") == "D-15-a_b-2"


def test_scheduler_without_dask_says_how_to_install(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)    # import distributed -> ImportError
    with pytest.raises(ImportError, match=r'pip install "tractor-ride\[dask\]"'):
        run_study("toy", [Case("a", FN, {"x": 1})], tmp_path, scheduler="tcp://127.0.0.1:8786", progress=False)


def test_a_local_dask_cluster_gives_the_same_results(tmp_path, log_dir):
    import distributed   # in the test extra: CI must run this test, not skip it
    cases = toy_cases(log_dir)
    local = run_study("local", cases, tmp_path, workers=2, progress=False)
    t0 = time.perf_counter()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40) as cluster:
        startup = time.perf_counter() - t0
        res = run_study("dask", cases, tmp_path, scheduler=cluster.scheduler_address, progress=False)
        with distributed.Client(cluster) as client:
            again = run_study("dask", cases, tmp_path, scheduler=client, progress=False, resume=False)
    assert all(deep_equal(local[i], res[i]) and deep_equal(local[i], again[i]) for i in local)
    prov = json.loads((tmp_path / "dask" / "x1" / "provenance.json").read_text())
    assert prov["worker"]["executor"] == "dask" and prov["worker"]["dask_worker"].startswith("tcp://")
    assert calls(log_dir) == 3 * len(cases)
    print(f"LocalCluster startup {startup:.2f} s")


def test_progress_line_per_case_with_the_time_left(tmp_path, log_dir, capsys):
    cases = toy_cases(log_dir, xs=(1, 2, 3), sleep_s=0.6)
    run_study("toy", cases, tmp_path, workers=1)
    lines = capsys.readouterr().err.splitlines()
    assert [ln.split()[0] for ln in lines[:3]] == ["[1/3]", "[2/3]", "[3/3]"]
    # in this process, one after the other: the mean time of the finished cases times the cases left
    walls = []
    for ln, n_left in zip(lines[:2], (2, 1)):
        m = re.fullmatch(r"\[\d/3\] toy x\d (\d+\.\d) s, about (\d+) s left", ln)
        assert m, ln
        walls.append(float(m.group(1)))
        expected = sum(walls) / len(walls) * n_left
        assert abs(int(m.group(2)) - expected) <= 0.5 + 0.05 * n_left, ln     # printed to 0.1 s and to 1 s
    assert "left" not in lines[2] and lines[3].startswith("toy: 3 run, 0 cached, 0 failed in ")


def test_several_studies_share_one_executor_and_are_stored_apart(tmp_path, log_dir, capsys):
    a = Study("a", toy_cases(log_dir, xs=(1, 2)))
    b = Study("b", toy_cases(log_dir, xs=(3,)) + [Case("bad", FN, {"x": 9, "fail": True})])
    with pytest.raises(StudyError) as info:
        run_studies([a, b], tmp_path, workers=2)
    assert set(info.value.failed) == {"b"} and list(info.value.failed["b"]) == ["bad"]
    assert list(info.value.results["a"]) == ["x1", "x2"] and list(info.value.results["b"]) == ["x3"]
    err = capsys.readouterr().err
    assert "[4/4] " in err and "2 studies: 3 run, 0 cached, 1 failed" in err
    assert "study 'b': 1 of 2 cases failed: bad" in str(info.value)
    res = run_studies([a, Study("b", b.cases[:1])], tmp_path, workers=2, progress=False)
    assert calls(log_dir) == 3 and res["a"]["x2"]["y"] == 4 and res["b"]["x3"]["y"] == 9
    assert sorted(load_study("a", tmp_path)) == ["x1", "x2"] and sorted(load_study("b", tmp_path)) == ["x3"]
    with pytest.raises(ValueError, match="unique"):
        run_studies([a, a], tmp_path, progress=False)


def test_equal_cases_of_two_studies_run_once_and_each_study_stores_its_copy(tmp_path, log_dir, capsys):
    a = Study("a", toy_cases(log_dir, xs=(1, 2)))
    b = Study("b", [Case("same-as-x2", FN, dict(a.cases[1].kwargs)), *toy_cases(log_dir, xs=(3,))])
    res = run_studies([a, b], tmp_path, workers=2)
    assert calls(log_dir) == 3                                        # x1, x2 (for both) and x3
    assert deep_equal(res["b"]["same-as-x2"], res["a"]["x2"]) and res["b"]["x3"]["y"] == 9
    assert deep_equal(load_study("b", tmp_path)["same-as-x2"], res["a"]["x2"])
    assert "b same-as-x2 = a x2 (cached)" in capsys.readouterr().err
    assert run_studies([a, b], tmp_path, progress=False)["b"]["same-as-x2"]["y"] == 4 and calls(log_dir) == 3


def test_inputs_are_part_of_the_hash_and_a_changed_input_reruns(tmp_path, log_dir):
    plain = Case("a", FN, {"x": 1, "log_dir": str(log_dir)})
    assert Case("a", FN, plain.kwargs, inputs="").hash == plain.hash      # no inputs: the hash of (fn, kwargs)
    assert Case("a", FN, plain.kwargs, inputs="v1").hash != plain.hash
    run_study("s", [Case("a", FN, plain.kwargs, inputs="v1")], tmp_path, progress=False)
    run_study("s", [Case("a", FN, plain.kwargs, inputs="v1")], tmp_path, progress=False)
    assert calls(log_dir) == 1
    run_study("s", [Case("a", FN, plain.kwargs, inputs="v2")], tmp_path, progress=False)
    assert calls(log_dir) == 2


def test_source_fingerprint_follows_code_and_data_but_not_the_drawing(tmp_path):
    root = tmp_path / "repo"
    for rel, text in (("mbs/models/m.py", "K = 1\n"), ("mbs/report/r.py", "draw = 1\n"),
                      ("data/p.toml", "k = 1\n"), ("validation/v.py", "x = 1\n"), ("mbs/notes.txt", "a")):
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    fp = source_fingerprint.__wrapped__
    base = fp(root)
    (root / "mbs/report/r.py").write_text("draw = 2\n")
    (root / "mbs/notes.txt").write_text("b")
    assert fp(root) == base
    for rel, text in (("data/p.toml", "k = 2\n"), ("mbs/models/m.py", "K = 2\n"), ("validation/v.py", "x = 2\n")):
        (root / rel).write_text(text)
        assert fp(root) != base, rel
        base = fp(root)


# ------------------------------------------------------------------------------- the report's studies
def _imports(path) -> list[tuple[str, list[str]]]:
    """(module, names) of every import statement in a file (relative imports resolved to mbs.report)."""
    import ast
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out += [(a.name, []) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            out.append((node.module or "", [a.name for a in node.names]))
    return out


ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


def test_report_modules_only_read_and_draw():
    """No model, solver or analysis below the studies is imported by the report: every run is a case."""
    below = ("mbs.runs", "mbs.analysis", "mbs.solver", "mbs.flexible", "mbs.models.")
    for f in sorted((ROOT / "mbs" / "report").glob("*.py")):
        for mod, names in _imports(f):
            full = [mod] + [f"{mod}.{n}" for n in names if f"{mod}.{n}" != "mbs.models.DATA_DIR"]   # data path only
            assert not any(m.startswith(below) for m in full), (f.name, mod)
            assert not (mod == "mbs" and {"runs", "models", "solver"} & set(names)), (f.name, names)


def test_no_module_imports_another_modules_private_names():
    for f in sorted(list((ROOT / "mbs").rglob("*.py")) + list((ROOT / "validation").glob("*.py"))):
        for mod, names in _imports(f):
            private = [n for n in names if n.startswith("_") and not n.startswith("__")]
            assert not private, (str(f.relative_to(ROOT)), mod, private)


def test_every_report_section_names_its_studies_with_importable_cases():
    import mbs.report as R
    names = []
    for title, mod in R.SECTIONS:
        for quick in (True, False):
            for key, st in mod.studies(quick, {}).items():
                assert isinstance(st, Study) and st.cases, (title, key)
                assert all(c.inputs == source_fingerprint() for c in st.cases), (title, key)
                names.append(st.name)
    assert len(names) == len(set(names))          # a study is stored under its own name, quick apart from full
    assert {"boom-suspension", "wheel-loader-half", "tractor", "tractor-rides", "tractor-flexible",
            "validation", "wheel-loader-5dof"} <= set(names)


def test_a_kept_section_is_restored_only_for_the_same_key(tmp_path):
    from mbs.report import section_cache as SC
    runs_dir, out = tmp_path / "_runs", tmp_path / "out"
    (out / "sub").mkdir(parents=True)
    (out / "other.txt").write_text("not the section's")

    def draw():
        (out / "fig.png").write_bytes(b"png")
        (out / "sub" / "t.csv").write_text("a,b\n")
        return "text"

    assert SC.draw(runs_dir, "sec", "k1", out, draw) == "text"
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    assert SC.restore(runs_dir, "sec", "k2", fresh) is None and not any(fresh.iterdir())
    assert SC.restore(runs_dir, "sec", "k1", fresh) == "text"
    assert sorted(p.relative_to(fresh).as_posix() for p in fresh.rglob("*") if p.is_file()) == ["fig.png", "sub/t.csv"]
    (runs_dir / "_report" / "sec" / "files" / "fig.png").unlink()      # a kept file lost: drawn again
    assert SC.restore(runs_dir, "sec", "k1", tmp_path / "again") is None


def test_a_section_key_follows_its_cases_quick_and_overrides():
    from mbs.report import section_cache as SC
    a = {"s": Study("s", [Case("a", FN, {"x": 1})])}
    b = {"s": Study("s", [Case("a", FN, {"x": 2})])}
    k = SC.key("m", False, {}, a)
    assert k == SC.key("m", False, {}, a)
    assert len({k, SC.key("m", False, {}, b), SC.key("m", True, {}, a), SC.key("m", False, {"body": "flexible"}, a),
                SC.key("n", False, {}, a)}) == 5


def test_time_left_uses_the_wall_time_of_an_earlier_run_of_a_case(tmp_path, log_dir, capsys):
    cases = toy_cases(log_dir, xs=(1, 2, 3))
    run_study("toy", cases, tmp_path, workers=1, progress=False)
    for c in cases:               # pretend the earlier runs took 100, 200 and 300 s
        f = tmp_path / "toy" / c.id / "provenance.json"
        prov = json.loads(f.read_text())
        f.write_text(json.dumps(dict(prov, wall_time_s=100.0 * c.kwargs["x"])))
    run_study("toy", cases, tmp_path, workers=1, resume=False)
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].endswith("about 8 min 20 s left")          # x2 and x3 still to run: 200 + 300 s
    assert lines[1].endswith("about 5 min 00 s left") and "left" not in lines[2]
