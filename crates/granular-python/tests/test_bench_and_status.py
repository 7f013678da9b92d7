"""`bench` and `status` against the command line: the same report as `granular bench
--json` on a tiny projection (compared key by key, every number that does not come from
a clock equal), and the same lines as `granular status`. Nothing here judges a speed."""

from __future__ import annotations

import inspect
import signal
import subprocess
import sys

import pytest

import granular
from conftest import tiny_study
from granular import _native
from test_threads_and_signals import ENOUGH_STEPS, steps_of_this_thread_during

# what a clock measured, or a rate or ratio computed from it: compared by presence and
# type only (and the rates only where their entry says the clock resolved it)
TIMED = {
    "seconds",
    "resolved",
    "collisions_per_second",
    "ratio",
    "speedup",
    "speedup_by_repeat",
    "ns_per_collision",
    "seconds_all_cases",
    "core_hours",
    "time_per_second",
    "events_per_second",
}
RATES = {"collisions_per_second", "ratio", "speedup", "ns_per_collision", "time_per_second", "events_per_second"}


def assert_same_report(a, b, path=""):
    """`a` and `b` hold the same fields and the same untimed values."""
    if isinstance(a, dict):
        assert isinstance(b, dict), path
        assert set(a) - RATES == set(b) - RATES, f"{path}: {sorted(set(a) ^ set(b))}"
        for x in (a, b):
            if x.get("resolved") is False:
                assert not (set(x) & RATES), f"{path}: a rate without the clock's resolution"
                assert x.get("speedup_by_repeat", []) == [], path
        for k in set(a) & set(b):
            if k in TIMED:
                assert isinstance(a[k], type(b[k])) or {type(a[k]), type(b[k])} <= {int, float}, f"{path}.{k}"
            else:
                assert_same_report(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same_report(x, y, f"{path}[{i}]")
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def test_projection_equals_the_cli_report(cli, tmp_path, study_file):
    args = ["--config", str(study_file), "--engine", "fast", "--engine", "hybrid", "--t-max", "6", "--phase-at", "2"]
    want = cli.json(["bench", "--projection", *args, "--json"], tmp_path)
    got = granular.bench(
        projection=True,
        config=study_file,
        engines=["fast", "hybrid"],
        t_max=6,
        phase_at=[2],
        progress=False,
    )
    # the build may differ (a debug binary, the wheel's release build); the program not
    for k in ["name", "version", "git_revision"]:
        assert got["program"][k] == want["program"][k]
    del got["program"], want["program"]
    assert_same_report(got, want)
    # the projection alone: no other section, the engine table empty
    assert set(got) == {"clock", "engines", "projection"} and got["engines"] == []
    p = got["projection"]
    assert (p["study"], p["realizations"], p["t_max"], p["phases"]) == ("tiny", 8, 6.0, [2.0])
    assert [c["name"] for c in p["cases"]] == ["delta_0.01", "delta_0.05"]
    assert [e["engine"] for e in p["engines"]] == ["fast", "hybrid"]
    for c in p["comparisons"]:
        # the same realization: the engines see the same collisions, phase by phase
        fast, hybrid = c["runs"]
        assert fast["counters"] == hybrid["counters"]
        assert [q["collisions"] for q in fast["phases"]] == [q["collisions"] for q in hybrid["phases"]]
        assert sum(q["collisions"] for q in fast["phases"]) == fast["counters"]["collisions"]
    for e in p["engines"]:
        assert e["core_hours"] == pytest.approx(e["seconds_all_cases"] * 8 / 3600, rel=1e-12)


def test_bench_prints_the_cli_table_to_stderr(cli, tmp_path, study_file, capsys):
    args = ["--config", str(study_file), "--engine", "fast", "--t-max", "3"]
    want = cli.run(["bench", "--projection", *args], tmp_path).stdout.splitlines()
    granular.bench(projection=True, config=study_file, engines="fast", t_max=3)
    got = capsys.readouterr().err.splitlines()
    assert len(got) == len(want)
    # the same lines, apart from the numbers a clock gave
    assert got[0] == want[0] and got[1] == want[1]
    for g, w in zip(got, want):
        assert g.split()[:3] == w.split()[:3]


def test_status_is_what_the_cli_prints(cli, tmp_path, study_file):
    cli.run(["run", str(study_file), "--out", "r", "--threads", "1"], tmp_path)
    cli.run(["slurm", str(study_file), "--tasks", "2", "--out", "study"], tmp_path)
    cli.run(["run", "study/config.toml", "--shard", "1/2", "--out", "study/shards/1", "--threads", "1"], tmp_path)
    want = cli.run(["status", "r", "study"], tmp_path).stdout.splitlines()
    run, slurm = granular.status(tmp_path / "r", tmp_path / "study")
    lines = [l.replace(f"{tmp_path}/", "") for l in run["lines"] + slurm["lines"]]
    assert lines == want
    assert run["kind"] == "run" and run["status"] == "complete" and run["complete"]
    assert run["cases"] == [
        {"name": "delta_0.01", "done": 8, "planned": 8},
        {"name": "delta_0.05", "done": 8, "planned": 8},
    ]
    assert run["shard"] is None and not run["unlocked"]
    assert slurm["kind"] == "slurm" and slurm["tasks"] == 2
    assert (slurm["complete"], slurm["in_progress"], slurm["not_started"]) == (1, 0, 1)
    assert slurm["shards"][0] == {"index": 0, "run": None}
    shard = slurm["shards"][1]["run"]
    assert shard["shard"] == {"index": 1, "count": 2} and shard["cases"][0]["planned"] == 4
    assert slurm["merged"] is None


def test_bench_takes_the_cli_defaults():
    lib = _native.defaults()
    assert inspect.signature(granular.bench).parameters["repeats"].default == lib["repeats"]


def test_bench_releases_the_gil(tmp_path):
    config = tmp_path / "s.toml"
    config.write_text(tiny_study(n=3000, realizations=4, t_max=256))
    steps = steps_of_this_thread_during(
        lambda: granular.bench(projection=True, config=config, engines=["heap"], progress=False)
    )
    assert steps >= ENOUGH_STEPS, f"{steps} steps of another thread during the bench"


# The child restores the default Ctrl-C handler first (see test_threads_and_signals.py).
BENCH_CHILD = """
import signal, sys, granular
signal.signal(signal.SIGINT, signal.default_int_handler)
try:
    granular.bench(projection=True, config=sys.argv[1], engines=["heap", "fast"])
except KeyboardInterrupt:
    sys.exit(3)
sys.exit(0)
"""


def test_ctrl_c_stops_the_bench_after_the_case_under_way(tmp_path):
    deltas = [round(0.001 * (k + 1), 3) for k in range(24)]
    config = tmp_path / "many.toml"
    config.write_text(
        tiny_study(n=5000, realizations=2, t_max=32).replace("delta = [0.01, 0.05]", f"delta = {deltas}")
    )
    child = subprocess.Popen(
        [sys.executable, "-c", BENCH_CHILD, str(config)], stderr=subprocess.PIPE, text=True
    )
    assert child.stderr is not None
    # the table's first case line: the bench is measuring
    lines = []
    for line in child.stderr:
        lines.append(line)
        if line.split()[:1] == ["delta_0.001"]:
            break
    child.send_signal(signal.SIGINT)
    _, rest = child.communicate(timeout=600)
    lines += rest.splitlines()
    assert child.returncode == 3, "".join(lines)
    assert any("granular: interrupt" in l for l in lines), "".join(lines)
    # stopped between cases: fewer than the 24 cases measured, no summary
    measured = {l.split()[0] for l in lines if l.startswith("delta_")}
    assert 0 < len(measured) < len(deltas), "".join(lines)
    assert not any(l.startswith("projected ") for l in lines)
