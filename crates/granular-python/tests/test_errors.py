"""Bad input raises ValueError with the command line's one-line message, and writes
nothing; a failed computation raises GranularError."""

from __future__ import annotations

import pytest

import granular


def cli_message(cli, args, cwd) -> str:
    p = cli.run(args, cwd, check=False)
    assert p.returncode == 2, p.stderr
    line = p.stderr.strip()
    assert "\n" not in line
    assert line.startswith("error: ")
    return line[len("error: ") :]


CASES = [
    # (CLI arguments, the Python call)
    (["simulate", "--n", "1", "--t-max", "4"], lambda d: granular.simulate(n=1, t_max=4)),
    (["simulate", "--n", "100", "--delta", "-1"], lambda d: granular.simulate(n=100, delta=-1)),
    (["simulate", "--engine", "warp"], lambda d: granular.simulate(engine="warp")),
    (["simulate", "--law", "warp"], lambda d: granular.simulate(law="warp")),
    (["simulate", "--law", "constant"], lambda d: granular.simulate(law="constant")),
    (["simulate", "--t-max", "inf"], lambda d: granular.simulate(t_max=float("inf"))),
    (["simulate", "--density", "0"], lambda d: granular.simulate(density=0)),
    (["run", "tiny.toml", "--threads", "0", "--out", "o"], lambda d: granular.run(d / "tiny.toml", threads=0, out=d / "o")),
    (["run", "tiny.toml", "--shard", "1-3", "--out", "o"], lambda d: granular.run(d / "tiny.toml", shard="1-3", out=d / "o")),
    (["run", "tiny.toml", "--shard", "3/3", "--out", "o"], lambda d: granular.run(d / "tiny.toml", shard="3/3", out=d / "o")),
    (["run", "tiny.toml", "--shard", "0/9", "--out", "o"], lambda d: granular.run(d / "tiny.toml", shard="0/9", out=d / "o")),
    (["run", "tiny.toml", "--checkpoint-seconds", "0", "--out", "o"], lambda d: granular.run(d / "tiny.toml", checkpoint_seconds=0, out=d / "o")),
    (["run", "tiny.toml", "--preset", "quick"], lambda d: granular.run(d / "tiny.toml", preset="quick")),
    (["run", "--preset", "huge"], lambda d: granular.run(preset="huge")),
    (["run", "missing.toml"], lambda d: granular.run(d / "missing.toml")),
    (["run", "bad.toml", "--out", "o"], lambda d: granular.run(d / "bad.toml", out=d / "o")),
    (["run", "--resume"], lambda d: granular.run(resume=True)),
    (["run", "--resume", "nowhere"], lambda d: granular.run(resume=d / "nowhere")),
    (["run", "--resume", "notarun"], lambda d: granular.run(resume=d / "notarun")),
    (["run", "tiny.toml", "--out", "notarun"], lambda d: granular.run(d / "tiny.toml", out=d / "notarun")),
    (["analyze", "notarun"], lambda d: granular.analyze(d / "notarun")),
    (["figures", "notarun"], lambda d: granular.figures(d / "notarun")),
    (["merge", "notarun", "--out", "m"], lambda d: granular.merge([d / "notarun"], d / "m")),
    (["status", "notarun"], lambda d: granular.status(d / "notarun")),
    (["status", "tiny.toml", "nowhere"], lambda d: granular.status(d / "tiny.toml", d / "nowhere")),
    (["simulate", "--engine", "soft", "--steps-per-contact", "8"], lambda d: granular.simulate(engine="soft", steps_per_contact=8)),
    (["simulate", "--engine", "soft", "--soft-a", "0.5"], lambda d: granular.simulate(engine="soft", soft_a=0.5)),
    (["simulate", "--engine", "soft", "--contact-time", "0.5"], lambda d: granular.simulate(engine="soft", contact_time=0.5)),
    (["simulate", "--law", "tabulated", "--diameter", "0"], lambda d: granular.simulate(law="tabulated", diameter=0)),
    (["simulate", "--engine", "soft", "--law", "step"], lambda d: granular.simulate(engine="soft", law="step")),
    (["bench", "--t-max", "0.5"], lambda d: granular.bench(t_max=0.5)),
    (["bench", "--repeats", "0"], lambda d: granular.bench(repeats=0)),
    (["bench", "--phase-at", "0.5"], lambda d: granular.bench(phase_at=[0.5])),
    (["bench", "--quick", "--phase-at", "8"], lambda d: granular.bench(quick=True, phase_at=[8])),
    (["bench", "--quick", "--config", "tiny.toml"], lambda d: granular.bench(quick=True, config=d / "tiny.toml")),
    (["bench", "--projection", "--engine", "warp"], lambda d: granular.bench(projection=True, engines=["warp"])),
    (["bench", "--projection", "--preset", "nope"], lambda d: granular.bench(projection=True, preset="nope")),
    (["bench", "--projection", "--config", "missing.toml"], lambda d: granular.bench(projection=True, config=d / "missing.toml")),
    (["bench", "--projection", "--preset", "paper", "--config", "tiny.toml"], lambda d: granular.bench(projection=True, preset="paper", config=d / "tiny.toml")),
    (["bench", "--projection", "--preset", "chi", "--engine", "fast"], lambda d: granular.bench(projection=True, preset="chi", engines="fast")),
    (["bench", "--projection", "--preset", "paper", "--engine", "soft"], lambda d: granular.bench(projection=True, preset="paper", engines=["soft"])),
    (["bench", "--projection", "--config", "bad.toml"], lambda d: granular.bench(projection=True, config=d / "bad.toml")),
]


@pytest.mark.parametrize("args,call", CASES, ids=[" ".join(a) for a, _ in CASES])
def test_bad_input_raises_value_error_with_the_cli_message(cli, tmp_path, study_file, monkeypatch, args, call):
    (tmp_path / "bad.toml").write_text(study_file.read_text().replace("n = 300", "n = 300\nm = 4"))
    (tmp_path / "notarun").mkdir()
    monkeypatch.chdir(tmp_path)
    want = cli_message(cli, args, tmp_path)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    with pytest.raises(ValueError) as e:
        call(tmp_path)
    # relative paths in the CLI's message, absolute ones in Python's
    assert str(e.value).replace(f"{tmp_path}/", "") == want
    assert sorted(p.name for p in tmp_path.rglob("*")) == before, "something was written"


def test_python_only_bad_input():
    with pytest.raises(ValueError, match="need at least 1"):
        granular.run(threads=-1)
    with pytest.raises(ValueError, match="--n -5: must not be negative"):
        granular.simulate(n=-5)
    with pytest.raises(ValueError, match="times: 2 is out of order"):
        granular.simulate(t_max=10, times=[4, 2])
    with pytest.raises(ValueError, match="not more than one"):
        granular.run(preset="quick", toml="version = 1")
    with pytest.raises(ValueError, match="back to"):
        granular.System(n=50).advance(10).advance(5)
    with pytest.raises(ValueError, match="boxes = 0"):
        granular.System(n=50, boxes=0)
    with pytest.raises(ValueError, match="frames"):
        granular.load(".", frames="polars")
    with pytest.raises(TypeError):
        granular.simulate(n="many")
    with pytest.raises(ValueError, match="--repeats -1: need at least 1"):
        granular.bench(repeats=-1)
    with pytest.raises(ValueError, match="name at least one"):
        granular.status()


def test_a_collapse_is_a_granular_error():
    with pytest.raises(granular.GranularError, match="inelastic collapse"):
        granular.simulate(n=100, law="constant", r=0.5, t_max=1e6)
    assert issubclass(granular.GranularError, RuntimeError)
