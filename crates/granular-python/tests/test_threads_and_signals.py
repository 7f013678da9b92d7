"""Long calls release the GIL; Ctrl-C stops a run after saving its state, as SIGINT
does for the command line, and the run resumes to the command line's tables."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import granular
from conftest import tiny_study
from test_run import files


def steps_of_this_thread_during(work) -> int:
    """Runs `work` on another thread and counts the steps of this thread's loop (each
    one needs the GIL) between the moments that thread enters and leaves `work`.

    With the GIL held for the whole call this thread cannot take a single step inside
    it; released, it takes one per millisecond or so. Counted by events, not timed, so
    a slow or loaded machine changes the count, not the verdict."""
    inside = threading.Event()
    left = threading.Event()

    def call():
        inside.set()
        try:
            work()
        finally:
            left.set()

    t = threading.Thread(target=call)
    t.start()
    inside.wait()
    steps = 0
    while not left.is_set():
        steps += 1
        time.sleep(0.001)
    t.join()
    return steps


# a call that held the GIL would allow at most a step or two of this thread (before it
# reaches the Rust code, and in Python's switch interval); each call here takes hundreds
# of steps with the GIL released
ENOUGH_STEPS = 20


def test_run_releases_the_gil(tmp_path):
    toml = tiny_study(n=3000, realizations=6, t_max=256)
    steps = steps_of_this_thread_during(
        lambda: granular.run(toml=toml, out=tmp_path / "r", threads=1, progress=False)
    )
    assert steps >= ENOUGH_STEPS, f"{steps} steps of another thread during a run"


def test_simulate_and_advance_release_the_gil():
    steps = steps_of_this_thread_during(lambda: granular.simulate(n=20000, t_max=1024))
    assert steps >= ENOUGH_STEPS, f"{steps} steps during simulate"
    s = granular.System(n=20000)
    steps = steps_of_this_thread_during(lambda: s.advance(1024))
    assert steps >= ENOUGH_STEPS and s.time == 1024, f"{steps} steps during advance"


# The child restores the default Ctrl-C handler first: started from a shell without job
# control (a CI script's background step), it inherits SIGINT ignored, and then neither
# Python nor the run reacts to it (as a program run under `nohup ... &` should not).
CHILD = textwrap.dedent(
    """
    import signal, sys, granular
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        granular.run(sys.argv[1], out=sys.argv[2], threads=1, checkpoint_seconds=0.2)
    except KeyboardInterrupt as e:
        print(f"KeyboardInterrupt: {e}", file=sys.stderr)
        sys.exit(3)
    sys.exit(0)
    """
)


def checkpointed(out: Path) -> int:
    """Realizations the run directory's manifest reports done (0 before it exists)."""
    try:
        manifest = json.loads((out / "manifest.json").read_text())
    except (OSError, ValueError):
        return 0
    return sum(c.get("realizations_done", 0) for c in manifest.get("cases", []))


def test_ctrl_c_saves_and_the_run_resumes_to_the_cli_tables(cli, tmp_path):
    study = tmp_path / "s.toml"
    study.write_text(tiny_study(n=3000, realizations=24, t_max=256))
    cli.run(["run", "s.toml", "--out", "whole", "--threads", "2"], tmp_path)
    out = tmp_path / "cut"
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(study), str(out)],
        cwd=tmp_path,
        stderr=subprocess.PIPE,
        text=True,
    )
    # wait for a checkpoint that holds a finished realization (on a loaded machine the
    # first checkpoints may hold none), then Ctrl-C
    deadline = time.monotonic() + 600
    while checkpointed(out) == 0 and time.monotonic() < deadline:
        time.sleep(0.02)
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=600)
    assert child.returncode == 3, err
    assert "granular: interrupt: finishing the current checkpoint, then stopping" in err
    assert f"continue with: granular run --resume {out}" in err
    data = granular.load(out)
    assert data.manifest["status"] == "interrupted"
    done = sum(c["realizations_done"] for c in data.manifest["cases"])
    assert 0 < done < 48, done
    # resumed from Python, the tables are those of the uninterrupted command-line run
    s = granular.run(resume=out, progress=False)
    assert s.status == "complete" and s.realizations == 48 - done
    assert files(tmp_path / "whole", "tables") == files(out, "tables")
    assert files(tmp_path / "whole", "state") == files(out, "state")


def test_a_system_advancing_in_one_thread_can_be_read_from_another():
    s = granular.System(n=20000)
    seen = []
    mover = threading.Thread(target=lambda: s.advance(512), daemon=True)
    reader = threading.Thread(target=lambda: seen.extend(s.time for _ in range(20)), daemon=True)
    mover.start()
    reader.start()
    mover.join(timeout=600)
    reader.join(timeout=600)
    assert not mover.is_alive() and not reader.is_alive(), "deadlock"
    assert len(seen) == 20 and all(t in (0.0, 512.0) for t in seen)
    assert s.time == 512.0
