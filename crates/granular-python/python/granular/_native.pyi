"""Type hints of the native module ``granular._native`` (the public API is in
``granular``; these take its keyword arguments, ``None`` meaning the default)."""

from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

class GranularError(RuntimeError):
    """A computation that failed (the command line's exit code 1)."""

def version() -> Tuple[str, str]: ...
def simulate(
    *,
    n: Optional[int] = ...,
    law: Optional[str] = ...,
    r0: Optional[float] = ...,
    delta: Optional[float] = ...,
    r: Optional[float] = ...,
    chi: Optional[float] = ...,
    density: Optional[float] = ...,
    t_max: Optional[float] = ...,
    times: Optional[Sequence[float]] = ...,
    seed: Optional[int] = ...,
    realization: Optional[int] = ...,
    engine: Optional[str] = ...,
    soft_a: Optional[float] = ...,
    contact_time: Optional[float] = ...,
    diameter: Optional[float] = ...,
    steps_per_contact: Optional[float] = ...,
    snapshots: Optional[bool] = ...,
) -> Dict[str, Any]: ...

class System:
    def __init__(
        self,
        *,
        n: Optional[int] = ...,
        law: Optional[str] = ...,
        r0: Optional[float] = ...,
        delta: Optional[float] = ...,
        r: Optional[float] = ...,
        chi: Optional[float] = ...,
        density: Optional[float] = ...,
        seed: Optional[int] = ...,
        realization: Optional[int] = ...,
        engine: Optional[str] = ...,
        soft_a: Optional[float] = ...,
        contact_time: Optional[float] = ...,
        diameter: Optional[float] = ...,
        steps_per_contact: Optional[float] = ...,
        boxes: Optional[int] = ...,
    ) -> None: ...
    def advance(self, t: float) -> None: ...
    @property
    def time(self) -> float: ...
    @property
    def n(self) -> int: ...
    @property
    def length(self) -> float: ...
    @property
    def boxes(self) -> int: ...
    @property
    def engine(self) -> str: ...
    @property
    def law(self) -> str: ...
    @property
    def energy(self) -> float: ...
    @property
    def events(self) -> int: ...
    @property
    def collisions(self) -> Tuple[int, int, int]: ...
    @property
    def positions(self) -> np.ndarray: ...
    @property
    def unwrapped_positions(self) -> np.ndarray: ...
    @property
    def velocities(self) -> np.ndarray: ...
    def clusters(self, boxes: Optional[int] = ...) -> Dict[str, Any]: ...

def run(
    *,
    config: Optional[str] = ...,
    preset: Optional[str] = ...,
    toml: Optional[str] = ...,
    out: Optional[str] = ...,
    threads: Optional[int] = ...,
    shard: Optional[str] = ...,
    resume: Any = ...,
    checkpoint_seconds: Optional[float] = ...,
    progress: Optional[bool] = ...,
) -> Dict[str, Any]: ...
def merge(dirs: List[str], out: str) -> Dict[str, Any]: ...
def load(dir: str) -> Tuple[str, List[Tuple[str, str, List[Tuple[str, List[str], np.ndarray]]]]]: ...
def analyze(dir: str, progress: bool) -> str: ...
def figures(dir: str) -> List[str]: ...
def presets() -> List[Tuple[str, str]]: ...
def status(dirs: List[str]) -> str: ...
def bench(
    *,
    projection: Optional[bool] = ...,
    quick: Optional[bool] = ...,
    t_max: Optional[float] = ...,
    preset: Optional[str] = ...,
    config: Optional[str] = ...,
    engines: Optional[List[str]] = ...,
    phase_at: Optional[List[float]] = ...,
    repeats: Optional[int] = ...,
    wall: Optional[bool] = ...,
    progress: Optional[bool] = ...,
) -> str: ...
def defaults() -> Dict[str, Any]: ...
