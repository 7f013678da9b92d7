"""`simulate` and `System` against the command line and against the physics."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import granular
from granular import _native


def bits(a) -> np.ndarray:
    return np.asarray(a, dtype=np.float64).view(np.uint64)


@pytest.mark.parametrize("engine", ["hybrid", "fast", "ghost", "reference"])
def test_simulate_equals_the_cli_bit_for_bit(cli, tmp_path, engine):
    args = ["simulate", "--n", "1500", "--t-max", "200", "--seed", "7", "--realization", "3"]
    want = cli.json(args + ["--engine", engine, "--json"], tmp_path)
    got = granular.simulate(n=1500, t_max=200, seed=7, realization=3, engine=engine)
    assert got.engine == want["engine"]
    # JSON numbers are shortest round-trip decimals: parsed back, they are the same bits
    assert np.array_equal(bits(got.times), bits(want["times"]))
    assert np.array_equal(bits(got.energy), bits(want["energy"]))
    assert got.collisions.tolist() == want["collisions_at"]
    assert int(got.collisions[-1]) == want["collisions"]
    assert int(got.elastic[-1]) == want["elastic"]
    assert int(got.inelastic[-1]) == want["inelastic"]
    assert got.events == want["events"]


def test_simulate_other_laws_equal_the_cli(cli, tmp_path):
    for flags, kwargs in [
        (["--law", "sticky"], dict(law="sticky")),
        (["--law", "smooth", "--chi", "2"], dict(law="smooth", chi=2.0)),
        (["--law", "constant", "--r", "0.95"], dict(law="constant", r=0.95)),
    ]:
        want = cli.json(["simulate", "--n", "400", "--t-max", "20", "--json", *flags], tmp_path)
        got = granular.simulate(n=400, t_max=20, **kwargs)
        assert np.array_equal(bits(got.energy), bits(want["energy"])), flags
        assert got.collisions.tolist() == want["collisions_at"], flags


# the soft contact's options, as flags of `granular simulate` and as keyword arguments
SOFT = [
    (["--engine", "soft", "--chi", "0.2", "--delta", "0.02"], dict(engine="soft", chi=0.2, delta=0.02)),
    (
        ["--engine", "soft", "--chi", "0.2", "--delta", "0.02", "--contact-time", "0.02",
         "--steps-per-contact", "32", "--diameter", "0.1", "--soft-a", "1.25"],
        dict(engine="soft", chi=0.2, delta=0.02, contact_time=0.02, steps_per_contact=32, diameter=0.1, soft_a=1.25),
    ),
    (
        ["--law", "tabulated", "--chi", "0.5", "--delta", "0.02", "--soft-a", "2", "--contact-time", "0.005"],
        dict(law="tabulated", chi=0.5, delta=0.02, soft_a=2.0, contact_time=0.005),
    ),
]


@pytest.mark.parametrize("flags,kwargs", SOFT, ids=[" ".join(f) for f, _ in SOFT])
def test_soft_options_equal_the_cli_bit_for_bit(cli, tmp_path, flags, kwargs):
    want = cli.json(["simulate", "--n", "300", "--t-max", "4", "--seed", "3", "--json", *flags], tmp_path)
    got = granular.simulate(n=300, t_max=4, seed=3, **kwargs)
    assert got.engine == want["engine"]
    assert np.array_equal(bits(got.times), bits(want["times"]))
    assert np.array_equal(bits(got.energy), bits(want["energy"])), flags
    assert got.collisions.tolist() == want["collisions_at"]
    assert (int(got.elastic[-1]), int(got.inelastic[-1])) == (want["elastic"], want["inelastic"])
    assert got.events == want["events"]
    # a System with the same options advances along the same trajectory
    s = granular.System(n=300, seed=3, **kwargs)
    for t, e, c in zip(got.times, got.energy, got.collisions):
        s.advance(t)
        assert s.energy == e and s.collisions[0] == c
    assert s.engine == want["engine"]


def test_soft_options_change_the_contact():
    base = granular.simulate(n=300, t_max=4, engine="soft", chi=0.2, delta=0.02)
    finer = granular.simulate(n=300, t_max=4, engine="soft", chi=0.2, delta=0.02, steps_per_contact=80)
    # twice the steps per contact: more time steps for the same time
    assert finer.events > base.events
    assert granular.System(n=300, engine="soft").law.startswith("soft")


def test_snapshots_are_the_particles_at_each_time():
    sim = granular.simulate(n=500, t_max=32, snapshots=True, seed=2)
    k = len(sim.times)
    assert sim.positions.shape == (k, 500) and sim.velocities.shape == (k, 500)
    assert np.all((sim.positions >= 0) & (sim.positions < sim.length))
    # energy per particle from the velocities; momentum stays zero
    e = 0.5 * np.mean(sim.velocities**2, axis=1)
    assert np.allclose(e, sim.energy, rtol=1e-12)
    assert np.all(np.abs(sim.velocities.sum(axis=1)) < 1e-9)
    assert np.all(np.diff(sim.collisions) >= 0)
    assert np.array_equal(sim.elastic + sim.inelastic, sim.collisions)
    # the same run without snapshots has the same energies
    again = granular.simulate(n=500, t_max=32, seed=2)
    assert np.array_equal(bits(again.energy), bits(sim.energy))


def test_custom_times_and_a_system_agree_with_simulate():
    times = [3.0, 10.0, 50.0]
    sim = granular.simulate(n=800, t_max=50, times=times, seed=4)
    assert sim.times.tolist() == times
    s = granular.System(n=800, seed=4)
    for t, e, c in zip(times, sim.energy, sim.collisions):
        s.advance(t)
        assert s.time == t
        assert s.energy == e
        assert s.collisions[0] == c


def test_system_exposes_particles_and_clusters():
    s = granular.System(n=1000, seed=5, delta=0.004).advance(128)
    x, u = s.positions, s.velocities
    assert x.shape == u.shape == (1000,)
    assert np.all(np.diff(s.unwrapped_positions) >= -1e-9)  # ring order kept
    c = s.clusters()
    assert c.boxes_total == 1000 == s.boxes
    assert int(c.size.sum()) == 1000
    assert len(c) == len(c.u_c) == len(c.sigma)
    # u_c and sigma recomputed from the particles each cluster holds
    for k in range(len(c)):
        members = np.flatnonzero(c.owner == k)
        assert len(members) == c.size[k]
        assert np.isclose(u[members].mean(), c.u_c[k], rtol=1e-9, atol=1e-12)
        assert np.isclose(u[members].var(), c.sigma[k], rtol=1e-6, atol=1e-15)
    # coarser boxes: fewer, larger clusters
    assert len(s.clusters(boxes=100)) <= len(c)
    # the arrays are handed over, not copied: numpy does not own their memory
    assert not x.flags["OWNDATA"] and x.base is not None


def test_python_defaults_are_the_librarys():
    lib = _native.defaults()
    soft = ["soft_a", "contact_time", "diameter", "steps_per_contact"]
    params = inspect.signature(granular.simulate).parameters
    for name in ["n", "r0", "delta", "r", "chi", "density", "seed", "realization", "engine", "t_max", *soft]:
        assert params[name].default == lib[name], name
    sys_params = inspect.signature(granular.System).parameters
    for name in ["n", "r0", "delta", "r", "chi", "density", "seed", "realization", "engine", *soft]:
        assert sys_params[name].default == lib[name], name
    # law: the library's (step), or soft with the soft engine, as on the command line
    assert params["law"].default is None and sys_params["law"].default is None
    assert lib["law"] == "step" and granular.System(n=10).law.startswith("step")
    assert inspect.signature(granular.run).parameters["checkpoint_seconds"].default == lib["checkpoint_seconds"]
