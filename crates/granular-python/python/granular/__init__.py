"""granular: exact event-driven simulation of the one-dimensional freely cooling
granular gas and its coarse-grained cluster dynamics (Shinde, Das & Rajesh), from Python.

The same library as the ``granular`` command, so the same seeds give the same numbers
bit for bit, and the same run directories::

    import granular
    sim = granular.simulate(n=2000, t_max=1024, seed=1)      # one realization
    sim.energy, sim.collisions                              # numpy arrays at sim.times
    s = granular.System(n=2000).advance(256)                # an engine you step
    s.clusters().sigma                                      # per-cluster arrays
    summary = granular.run(preset="quick", out="runs/q")    # an ensemble study
    data = granular.load("runs/q")                          # tables as DataFrames
    estimates = granular.analyze("runs/q")                  # exponents as a DataFrame
    granular.status("runs/q")                               # where it stands, as data
    soft = granular.simulate(n=2000, engine="soft", chi=0.2, delta=0.02, t_max=16)
    cost = granular.bench(projection=True, engines=["fast", "hybrid"])  # core-hours

Units: lengths in the initial mean spacing ``L/N``, velocities in the width of the
initial Gaussian. Bad input raises ``ValueError`` with the command line's one-line
message; a run stopped by Ctrl-C saves what it finished and raises
``KeyboardInterrupt`` (resume it with ``run(resume=DIR)``); a failed computation raises
``GranularError``. Long calls release the GIL.
"""

from __future__ import annotations

import json
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import GranularError

__all__ = [
    "Clusters",
    "GranularError",
    "Run",
    "RunSummary",
    "Simulation",
    "System",
    "analyze",
    "bench",
    "figures",
    "load",
    "merge",
    "presets",
    "run",
    "simulate",
    "status",
]

__version__, __git_revision__ = _native.version()

PathLike = Union[str, "os.PathLike[str]"]


@dataclass(frozen=True)
class Simulation:
    """One realization along its observation times (see :func:`simulate`).

    ``times``, ``energy`` (kinetic energy per particle) and the cumulative
    ``collisions``, ``elastic`` and ``inelastic`` counts have one entry per time;
    ``positions`` (wrapped into ``[0, length)``, particles in label order) and
    ``velocities`` are ``(len(times), n)`` arrays when asked for with
    ``snapshots=True``, else ``None``.
    """

    times: np.ndarray
    energy: np.ndarray
    collisions: np.ndarray
    elastic: np.ndarray
    inelastic: np.ndarray
    positions: Optional[np.ndarray]
    velocities: Optional[np.ndarray]
    n: int
    length: float
    law: str
    engine: str
    events: int
    wall_seconds: float
    collisions_per_second: float


def simulate(
    n: int = 20000,
    *,
    law: Optional[str] = None,
    r0: float = 0.1,
    delta: float = 0.004,
    r: Optional[float] = None,
    chi: float = 1.0,
    density: float = 1.0,
    t_max: float = 4096.0,
    times: Optional[Sequence[float]] = None,
    seed: int = 1,
    realization: int = 0,
    engine: str = "hybrid",
    soft_a: float = 1.5,
    contact_time: float = 0.01,
    diameter: float = 0.05,
    steps_per_contact: float = 40.0,
    snapshots: bool = False,
) -> Simulation:
    """Runs one realization, as ``granular simulate`` does, and returns its energy and
    collision counts at each observation time (and the particles, with ``snapshots``).

    The defaults are the paper's parameters. ``law`` is ``step`` (``r = r0`` above the
    approach speed ``delta``, elastic below; the default), ``constant`` (needs ``r``),
    ``smooth`` (``r = 1 - (1 - r0) min(1, (g/delta)^chi)``), ``sticky`` (ballistic
    aggregation), ``soft`` (contact forces, ``1 - r ≈ (v/delta)^chi``; the default with
    ``engine="soft"``, the only engine that runs it) or ``tabulated`` (the soft
    contact's measured two-body ``r(v)``, for an event-driven engine). ``times``
    defaults to ``1, 2, 4, ...`` below ``t_max``, and ``t_max``; given, they must
    increase and end at or before ``t_max``. ``engine`` is ``hybrid`` (the fastest),
    ``fast``, ``ghost``, ``heap`` or ``reference`` (same physics), or ``soft``.
    Realization ``realization`` under master seed ``seed`` is the same initial state as
    in a study with that seed.

    The soft contact (``law="soft"`` or ``"tabulated"``; docs/soft.md) is
    ``F = k xi^a + gamma xi^b dxi/dt`` with ``a = soft_a`` (3/2: Hertz) and ``b``,
    ``k``, ``gamma`` chosen from ``chi``, ``delta`` and ``contact_time`` (the duration
    of an elastic head-on contact at unit approach speed); ``diameter`` is the largest
    overlap allowed and ``steps_per_contact`` the time steps per contact (accuracy).
    These are ``granular simulate``'s ``--soft-a``, ``--contact-time``, ``--diameter``
    and ``--steps-per-contact``, with the same defaults and the same numbers.

    The GIL is released while the engine runs; Ctrl-C raises ``KeyboardInterrupt``.
    """
    d = _native.simulate(
        n=n,
        law=law,
        r0=r0,
        delta=delta,
        r=r,
        chi=chi,
        density=density,
        t_max=t_max,
        times=None if times is None else [float(t) for t in times],
        seed=seed,
        realization=realization,
        engine=engine,
        soft_a=soft_a,
        contact_time=contact_time,
        diameter=diameter,
        steps_per_contact=steps_per_contact,
        snapshots=snapshots,
    )
    return Simulation(
        times=d["times"],
        energy=d["energy"],
        collisions=d["collisions"],
        elastic=d["elastic"],
        inelastic=d["inelastic"],
        positions=d.get("positions"),
        velocities=d.get("velocities"),
        n=d["n"],
        length=d["length"],
        law=d["law"],
        engine=d["engine"],
        events=d["events"],
        wall_seconds=d["wall_seconds"],
        collisions_per_second=d["collisions_per_second"],
    )


@dataclass(frozen=True)
class Clusters:
    """The clusters of a system at one time (SPEC §2): maximal runs of occupied boxes.

    One entry per cluster, in ring order from box 0: ``size`` (particles ``m``),
    ``u_c`` (centre-of-mass velocity), ``sigma`` (velocity variance
    ``(1/m) sum (u_i - u_c)^2``), ``start`` (label of its first particle; labels run
    ``start, start+1, ...`` modulo ``n``), ``first_box`` and ``boxes`` (the boxes it
    spans). ``owner[i]`` is the cluster of particle ``i``; ``boxes_total`` the number
    of boxes ``B``.
    """

    size: np.ndarray
    u_c: np.ndarray
    sigma: np.ndarray
    start: np.ndarray
    first_box: np.ndarray
    boxes: np.ndarray
    owner: np.ndarray
    boxes_total: int

    def __len__(self) -> int:
        return len(self.size)


class System:
    """One realization in memory: an engine you advance to a time and look at.

    Takes the parameters of :func:`simulate` (without the times; the soft contact's
    too) and ``boxes``, the number of boxes for the clusters (default ``n``, as in a
    study)::

        s = granular.System(n=2000, delta=0.004, seed=3)
        s.advance(512)
        x, u = s.positions, s.velocities
        c = s.clusters()
        big = c.sigma[c.size >= 19]

    Every array is computed at the current time and handed to numpy without a copy
    (numpy owns the memory Rust filled). ``advance`` releases the GIL; Ctrl-C stops it
    with ``KeyboardInterrupt`` at a consistent time, and ``advance`` goes on from there.
    """

    def __init__(
        self,
        n: int = 20000,
        *,
        law: Optional[str] = None,
        r0: float = 0.1,
        delta: float = 0.004,
        r: Optional[float] = None,
        chi: float = 1.0,
        density: float = 1.0,
        seed: int = 1,
        realization: int = 0,
        engine: str = "hybrid",
        soft_a: float = 1.5,
        contact_time: float = 0.01,
        diameter: float = 0.05,
        steps_per_contact: float = 40.0,
        boxes: Optional[int] = None,
    ) -> None:
        self._native = _native.System(
            n=n,
            law=law,
            r0=r0,
            delta=delta,
            r=r,
            chi=chi,
            density=density,
            seed=seed,
            realization=realization,
            engine=engine,
            soft_a=soft_a,
            contact_time=contact_time,
            diameter=diameter,
            steps_per_contact=steps_per_contact,
            boxes=boxes,
        )

    def advance(self, t: float) -> "System":
        """Executes every collision up to time ``t`` (not before the current time);
        returns the system."""
        self._native.advance(float(t))
        return self

    @property
    def time(self) -> float:
        """The current time."""
        return self._native.time

    @property
    def n(self) -> int:
        """Number of particles."""
        return self._native.n

    @property
    def length(self) -> float:
        """Ring length ``L = n / density``."""
        return self._native.length

    @property
    def boxes(self) -> int:
        """Boxes of :meth:`clusters` by default."""
        return self._native.boxes

    @property
    def engine(self) -> str:
        """The engine's name."""
        return self._native.engine

    @property
    def law(self) -> str:
        """The restitution law, e.g. ``step r0=0.1 delta=0.004``."""
        return self._native.law

    @property
    def energy(self) -> float:
        """Kinetic energy per particle."""
        return self._native.energy

    @property
    def collisions(self) -> Tuple[int, int, int]:
        """``(collisions, elastic, inelastic)`` so far."""
        return self._native.collisions

    @property
    def events(self) -> int:
        """Events the engine executed (fewer than the collisions for ``ghost`` and
        ``hybrid`` once it has handed over; the time steps for ``soft``)."""
        return self._native.events

    @property
    def positions(self) -> np.ndarray:
        """Positions wrapped into ``[0, length)``, particles in label (ring) order."""
        return self._native.positions

    @property
    def unwrapped_positions(self) -> np.ndarray:
        """Positions continued across the end of the ring (no jump at ``length``)."""
        return self._native.unwrapped_positions

    @property
    def velocities(self) -> np.ndarray:
        """Velocities, in label order."""
        return self._native.velocities

    def clusters(self, boxes: Optional[int] = None) -> Clusters:
        """The clusters now, with ``boxes`` boxes (default :attr:`boxes`)."""
        return Clusters(**self._native.clusters(boxes))

    def __repr__(self) -> str:
        return f"System(n={self.n}, {self.law}, engine={self.engine}, t={self.time})"


@dataclass(frozen=True)
class RunSummary:
    """What :func:`run` (or :func:`merge`) did: the run directory, its status,
    realizations and collisions of this call, its wall time, the realizations planned
    per case, and the realizations done per case."""

    dir: Path
    status: str
    realizations: int
    collisions: int
    wall_seconds: float
    planned: int
    cases: Dict[str, int]


def _summary(d: Dict[str, Any]) -> RunSummary:
    return RunSummary(
        dir=Path(d["dir"]),
        status=d["status"],
        realizations=d["realizations"],
        collisions=d["collisions"],
        wall_seconds=d["wall_seconds"],
        planned=d["planned"],
        cases=dict(d["cases"]),
    )


def run(
    config: Optional[PathLike] = None,
    *,
    preset: Optional[str] = None,
    toml: Optional[str] = None,
    out: Optional[PathLike] = None,
    threads: Optional[int] = None,
    shard: Optional[str] = None,
    resume: Union[bool, PathLike] = False,
    checkpoint_seconds: float = 5.0,
    progress: bool = True,
) -> RunSummary:
    """Runs an ensemble study into a run directory, exactly as ``granular run`` does.

    The study is a configuration file ``config``, an embedded ``preset`` (see
    :func:`presets`), or configuration ``toml`` text; none of them: the ``quick``
    preset. ``out`` is the new run directory (default ``runs/<name>-<UTC time>``),
    ``threads`` the worker threads (default: all cores), ``shard`` ``"I/N"`` one of
    ``N`` shards. ``resume=DIR`` continues the run in ``DIR``; ``resume=True`` with
    ``out`` and a study starts it there or continues it (what a batch job repeats).

    Progress (a bar on a terminal, otherwise a line a minute) and messages go to
    ``sys.stderr``. The GIL is released while the study runs. Ctrl-C saves the
    finished realizations and raises ``KeyboardInterrupt`` saying how to resume.
    Results are bitwise identical to the command line's for the same study.
    """
    return _summary(
        _native.run(
            config=None if config is None else os.fspath(config),
            preset=preset,
            toml=toml,
            out=None if out is None else os.fspath(out),
            threads=threads,
            shard=shard,
            resume=resume if isinstance(resume, bool) else os.fspath(resume),
            checkpoint_seconds=checkpoint_seconds,
            progress=progress,
        )
    )


def merge(dirs: Sequence[PathLike], out: PathLike) -> RunSummary:
    """Combines shard run directories into the new run directory ``out``, as
    ``granular merge`` does (refused, writing nothing, unless they are one study with
    every realization once)."""
    return _summary(_native.merge([os.fspath(d) for d in dirs], os.fspath(out)))


def _use_pandas(frames: Optional[str]) -> bool:
    if frames not in (None, "pandas", "numpy"):
        raise ValueError(f"frames = {frames!r}: expected 'pandas', 'numpy' or None")
    if frames == "numpy":
        return False
    try:
        import pandas  # noqa: F401
    except ImportError:
        if frames == "pandas":
            raise
        return False
    return True


def _frame(columns: List[str], data: np.ndarray, pandas: bool) -> Any:
    if pandas:
        import pandas as pd

        return pd.DataFrame(data, columns=columns)
    return np.rec.fromarrays(list(data.T), names=columns)


@dataclass
class Run:
    """A run directory read back (see :func:`load`).

    ``tables[case][name]`` is the table ``tables/<case>/<name>.csv`` (a pandas
    ``DataFrame``, or a numpy record array without pandas), every value exactly the
    number written; ``manifest`` is ``manifest.json`` as a dict; ``laws[case]`` the
    case's restitution law.
    """

    dir: Path
    manifest: Dict[str, Any]
    tables: Dict[str, Dict[str, Any]] = field(default_factory=dict)
    laws: Dict[str, str] = field(default_factory=dict)

    @property
    def cases(self) -> List[str]:
        """The case names, in the study's order."""
        return list(self.tables)

    @property
    def config(self) -> Dict[str, Any]:
        """The resolved configuration."""
        return self.manifest["config"]

    def table(self, name: str, case: Optional[str] = None) -> Any:
        """Table ``name`` of ``case`` (which may be left out when the run has one case)."""
        if case is None:
            if len(self.tables) != 1:
                raise ValueError(f"name the case: one of {', '.join(self.tables)}")
            case = next(iter(self.tables))
        if case not in self.tables:
            raise ValueError(f"no case {case!r} (cases: {', '.join(self.tables)})")
        if name not in self.tables[case]:
            raise ValueError(
                f"no table {name!r} in case {case} (tables: {', '.join(self.tables[case])})"
            )
        return self.tables[case][name]


def load(run_dir: PathLike, *, frames: Optional[str] = None) -> Run:
    """Reads a run directory (of any run, from the command line or from :func:`run`):
    its manifest as a dict and its tables as pandas DataFrames, or numpy record arrays
    when pandas is not installed (or with ``frames="numpy"``)."""
    pandas = _use_pandas(frames)
    manifest_json, cases = _native.load(os.fspath(run_dir))
    out = Run(dir=Path(run_dir), manifest=json.loads(manifest_json))
    for case, law, tables in cases:
        out.laws[case] = law
        out.tables[case] = {
            name: _frame(columns, data, pandas) for name, columns, data in tables
        }
    return out


_ESTIMATE_COLUMNS = [
    "id",
    "symbol",
    "value",
    "uncertainty",
    "status",
    "paper_value",
    "paper_uncertainty",
    "uncertainty_method",
    "fit_se",
    "replicas_used",
    "kind",
    "description",
    "method",
    "fit_range",
    "reason",
    "relation",
    "verdict",
    "paper_source",
]


def analyze(
    run_dir: PathLike, *, progress: bool = True, frames: Optional[str] = None
) -> Any:
    """Estimates every exponent of the paper from a run directory with jackknife errors,
    as ``granular analyze`` does, writing ``analysis.json`` and ``report.md`` there.

    Returns one row per estimate, indexed by ``id``: ``symbol``, ``value``,
    ``uncertainty``, ``status`` (``ok``, ``unreliable``, ``insufficient_data``), the
    paper's value, the fit ranges and the reason when not ``ok`` (a DataFrame, or a
    numpy record array without pandas). The whole ``analysis.json`` is in
    ``df.attrs["analysis"]`` (pandas). What the command line prints as warnings (a run
    that is not complete, cases with fewer realizations than a per-realization point
    needs) is raised as a ``UserWarning`` each, and is in ``analysis.json``'s
    ``warnings``.
    """
    pandas = _use_pandas(frames)
    out = json.loads(_native.analyze(os.fspath(run_dir), progress))
    for w in out.get("warnings", []):
        warnings.warn(f"granular: {w}", UserWarning, stacklevel=2)
    rows = out["rows"]
    if pandas:
        import pandas as pd

        df = pd.DataFrame([{c: r.get(c) for c in _ESTIMATE_COLUMNS} for r in rows])
        df = df.set_index("id")
        df.attrs["analysis"] = out
        return df

    def num(v: Any) -> float:
        return float("nan") if v is None else float(v)

    numeric = {"value", "uncertainty", "paper_value", "paper_uncertainty", "fit_se"}
    arrays = []
    for c in _ESTIMATE_COLUMNS:
        if c in numeric:
            arrays.append(np.array([num(r.get(c)) for r in rows], dtype=float))
        elif c == "replicas_used":
            arrays.append(np.array([r.get(c) or 0 for r in rows], dtype=np.int64))
        else:
            arrays.append(np.array(["" if r.get(c) is None else str(r.get(c)) for r in rows]))
    return np.rec.fromarrays(arrays, names=_ESTIMATE_COLUMNS)


def figures(run_dir: PathLike) -> List[Path]:
    """Draws the paper's figures and the energy figure into ``run_dir/figures/`` (PNG
    and SVG), as ``granular figures`` does; returns the files written."""
    return [Path(p) for p in _native.figures(os.fspath(run_dir))]


def presets() -> Dict[str, str]:
    """The embedded study presets: name -> TOML text (``quick`` runs in minutes)."""
    return dict(_native.presets())


def status(*dirs: PathLike) -> List[Dict[str, Any]]:
    """Where run directories and ``granular slurm`` study directories stand, from their
    files, as ``granular status DIR...`` prints it: one dict per directory.

    A run directory gives ``kind="run"``, ``dir``, ``status`` (``running``,
    ``interrupted``, ``failed``, ``complete``), ``unlocked`` (marked running but no
    process holds it), ``shard`` (``{"index", "count"}`` or ``None``), ``cases`` (one
    ``{"name", "done", "planned"}`` each, realizations counted in the state files) and
    ``complete``. A Slurm study gives ``kind="slurm"``, ``dir``, ``tasks``, the counts
    ``complete``, ``in_progress`` and ``not_started``, ``shards`` (``{"index",
    "run"}``, ``run`` as above or ``None`` if not started) and ``merged`` (as above, or
    ``None``). Each dict's ``lines`` are the lines the command prints for it. A
    directory that is neither raises ``ValueError`` with the command's message.
    """
    if not dirs:
        raise ValueError("status: name at least one run directory or Slurm study directory")
    return json.loads(_native.status([os.fspath(d) for d in dirs]))


def bench(
    *,
    projection: bool = False,
    quick: bool = False,
    t_max: Optional[float] = None,
    preset: Optional[str] = None,
    config: Optional[PathLike] = None,
    engines: Optional[Union[str, Sequence[str]]] = None,
    phase_at: Optional[Sequence[float]] = None,
    repeats: int = 1,
    wall: bool = False,
    progress: bool = True,
) -> Dict[str, Any]:
    """What the engines cost, as ``granular bench --json`` reports it: a dict with the
    same keys (``program``, ``clock``, ``engines``, ``soft``, ``scaling``,
    ``observation``, ``projection``; a section that did not run is left out, the
    engine table empty).

    The full bench (an hour or more) times the heap, fast and ghost engines on the
    paper's system to ``t_max`` (default 2048), the soft contacts, the ensemble's
    thread scaling, the cost of observation, and a study's projected core-hours per
    engine; ``quick=True`` runs a short version (``t = 0..256``, no projection).
    ``projection=True`` runs the projection alone: one realization of each case of the
    study (``preset``, default ``paper``, or the file ``config``) from ``t = 0`` to
    ``t_max`` (default: the study's last time), by each of ``engines`` (names, the
    first the baseline; default: fast, heap, ghost, hybrid and the study's own),
    split into phases at ``phase_at`` (default 2048 and 8192). ``repeats`` interleaved
    repeats give medians; the clock is the measuring thread's CPU time, or the wall
    clock with ``wall=True``. A rate the clock did not resolve is left out and its
    entry says ``resolved: False``.

    With ``progress`` the table's lines go to ``sys.stderr`` as they are measured. The
    GIL is released while it measures; Ctrl-C stops it after the measurement under way
    with ``KeyboardInterrupt``. Bad input raises ``ValueError`` with the command
    line's message, before anything is measured.
    """
    if isinstance(engines, str):
        engines = [engines]
    return json.loads(
        _native.bench(
            projection=projection,
            quick=quick,
            t_max=None if t_max is None else float(t_max),
            preset=preset,
            config=None if config is None else os.fspath(config),
            engines=None if engines is None else list(engines),
            phase_at=None if phase_at is None else [float(t) for t in phase_at],
            repeats=repeats,
            wall=wall,
            progress=progress,
        )
    )
