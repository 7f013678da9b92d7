"""`run`, `merge`, `load`, `analyze`, `figures` against the command line on the same
study: the same run directories, bit for bit."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import granular
from conftest import tiny_study


def files(d: Path, sub: str) -> dict:
    return {p.relative_to(d).as_posix(): p.read_bytes() for p in sorted((d / sub).rglob("*")) if p.is_file()}


def assert_same_run(a: Path, b: Path) -> None:
    for sub in ["tables", "state"]:
        fa, fb = files(a, sub), files(b, sub)
        assert fa.keys() == fb.keys(), sub
        for k in fa:
            assert fa[k] == fb[k], f"{k} differs between {a} and {b}"
    assert (a / "config.toml").read_bytes() == (b / "config.toml").read_bytes()


def test_run_equals_the_cli_bit_for_bit(cli, tmp_path, study_file):
    cli.run(["run", str(study_file), "--out", "cli", "--threads", "1"], tmp_path)
    s = granular.run(study_file, out=tmp_path / "py", threads=2, progress=False)
    assert s.status == "complete"
    assert s.dir == tmp_path / "py"
    assert s.cases == {"delta_0.01": 8, "delta_0.05": 8}
    assert_same_run(tmp_path / "cli", tmp_path / "py")
    # the same study given as text, and the CLI resumes what Python wrote (nothing to do)
    granular.run(toml=study_file.read_text(), out=tmp_path / "text", progress=False)
    assert_same_run(tmp_path / "cli", tmp_path / "text")
    p = cli.run(["run", "--resume", "py"], tmp_path)
    assert "done: the run was already complete" in p.stdout


def test_shards_merge_to_one_run_across_front_ends(cli, tmp_path, study_file):
    cli.run(["run", str(study_file), "--out", "whole", "--threads", "1"], tmp_path)
    granular.run(study_file, out=tmp_path / "s0", shard="0/2", progress=False)
    cli.run(["run", str(study_file), "--shard", "1/2", "--out", "s1"], tmp_path)
    m = granular.merge([tmp_path / "s1", tmp_path / "s0"], tmp_path / "all")
    assert m.status == "complete" and m.cases["delta_0.01"] == 8
    assert files(tmp_path / "whole", "tables") == files(tmp_path / "all", "tables")


def test_load_reads_every_value_as_written(cli, tmp_path, study_file):
    cli.run(["run", str(study_file), "--out", "r"], tmp_path)
    data = granular.load(tmp_path / "r")
    assert data.cases == ["delta_0.01", "delta_0.05"]
    assert data.manifest["status"] == "complete"
    assert data.config["system"]["n"] == 300
    assert data.laws["delta_0.01"].startswith("step")
    for case in data.cases:
        csvs = sorted((tmp_path / "r" / "tables" / case).glob("*.csv"))
        assert sorted(data.tables[case]) == [p.stem for p in csvs]
        for p in csvs:
            lines = p.read_text().splitlines()
            header = lines[0].split(",")
            want = np.array([[float(v) for v in l.split(",")] for l in lines[1:]]).reshape(-1, len(header))
            df = data.tables[case][p.stem]
            assert list(df.columns) == header
            got = df.to_numpy()
            # same bits, NaN included
            assert np.array_equal(got.view(np.uint64), want.view(np.uint64)), p
    e = data.table("energy", "delta_0.01")
    assert e["t"].iloc[0] == 1.0 and e["count"].iloc[0] == 8
    with pytest.raises(ValueError, match="name the case"):
        data.table("energy")


def test_load_without_pandas_gives_record_arrays(cli, tmp_path, study_file, monkeypatch):
    cli.run(["run", str(study_file), "--out", "r"], tmp_path)
    monkeypatch.setitem(__import__("sys").modules, "pandas", None)  # import pandas fails
    data = granular.load(tmp_path / "r")
    e = data.tables["delta_0.05"]["energy"]
    assert isinstance(e, np.recarray)
    assert e.dtype.names == ("t", "mean", "stderr", "count")
    assert e.t[0] == 1.0
    with pytest.warns(UserWarning, match="8 realizations, fewer than the 10"):
        est = granular.analyze(tmp_path / "r", progress=False)
    assert isinstance(est, np.recarray) and "x1" in est.id


def test_analyze_writes_what_the_cli_writes(cli, tmp_path, monkeypatch):
    (tmp_path / "s.toml").write_text(tiny_study(realizations=6, t_max=64))
    cli.run(["run", "s.toml", "--out", "r"], tmp_path)
    cli.run(["analyze", "r"], tmp_path)
    cli_json = (tmp_path / "r" / "analysis.json").read_text()
    monkeypatch.chdir(tmp_path)
    with pytest.warns(UserWarning, match="6 realizations, fewer than the 10"):
        df = granular.analyze("r", progress=False)
    # the same analysis file, rewritten by Python
    assert (tmp_path / "r" / "analysis.json").read_text() == cli_json
    assert df.index.name == "id" and "x1" in df.index
    assert set(df["status"]) <= {"ok", "unreliable", "insufficient_data"}
    assert df.attrs["analysis"]["replicas"] == 4
    row = df.loc["x1"]
    assert row["symbol"] == "x1"
    assert row["value"] is None or math.isnan(row["value"]) or row["value"] > 0
    figs = granular.figures("r")
    assert len(figs) >= 20 and all(f.exists() for f in figs)
    assert {f.suffix for f in figs} == {".png", ".svg"}


def test_presets_are_the_embedded_ones(cli, tmp_path):
    p = granular.presets()
    # the same names, in the same order, as the command line lists
    listed = cli.run(["presets"], tmp_path).stdout.splitlines()
    assert list(p) == [line.split()[0] for line in listed]
    assert list(p)[:2] == ["quick", "paper"]
    assert p["quick"] == cli.run(["presets", "quick"], tmp_path).stdout
