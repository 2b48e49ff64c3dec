"""Tests of the Python bindings against the Rust CLI (`enskog eval --json`) and the batch API.

The CLI is taken from $ENSKOG_CLI, else <repo>/target/release/enskog, else `cargo run --release`.
"""

import doctest
import json
import os
import pickle
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import enskog

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = sorted([*ROOT.glob("examples/*.json"), *ROOT.glob("examples/*.toml")])
PY_EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def cli_command():
    if os.environ.get("ENSKOG_CLI"):
        return [os.environ["ENSKOG_CLI"]]
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    if (target / "release" / "enskog").exists():
        return [str(target / "release" / "enskog")]
    return ["cargo", "run", "--quiet", "--release", "-p", "enskog-cli", "--"]


def cli(path_or_text, *args):
    """(exit code, stdout, stderr) of `enskog eval`; a str that is not a path is passed on stdin."""
    if isinstance(path_or_text, Path):
        cmd, stdin = [*cli_command(), "eval", str(path_or_text), *args], None
    else:
        cmd, stdin = [*cli_command(), "eval", "-", *args], path_or_text
    p = subprocess.run(cmd, input=stdin, capture_output=True, text=True, cwd=ROOT)
    return p.returncode, p.stdout, p.stderr


def cli_json(path):
    code, out, err = cli(path, "--json")
    assert code == 0, err
    return json.loads(out)


def test_examples_are_found():
    names = {p.name for p in EXAMPLES}
    assert {"binary-glass-steel.json", "ternary.toml", "disks-2d.json", "tracer.json"} <= names


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_single_state_equals_cli(path):
    expected = cli_json(path)
    doc = enskog.load_input(path)
    # The schema form: the same validation and state as the CLI, every output bit for bit.
    got = enskog.evaluate(doc).to_dict()
    assert got == expected
    assert enskog.evaluate(**doc).to_dict() == expected
    # The Mixture form, at the CLI's number densities.
    mix = enskog.Mixture(
        dimension=doc["dimension"],
        species=doc["species"],
        restitution=doc["restitution"],
        contact_model=doc.get("contact_model"),
    )
    r = enskog.evaluate(mix, number_density=expected["number_density"], temperature=doc["temperature"])
    assert r.to_dict() == expected
    # Attribute and mapping access; arrays for vectors and matrices.
    s = len(mix)
    assert r.shear_viscosity == r["shear_viscosity"] == expected["shear_viscosity"]
    assert isinstance(r.temperature_ratios, np.ndarray) and r.temperature_ratios.shape == (s,)
    assert r.mutual_diffusion.shape == (s, s)
    assert r.mutual_diffusion[0, s - 1] == expected["mutual_diffusion"][0][s - 1]
    assert r.reduced.scales.eta0 == expected["reduced"]["scales"]["eta0"]
    assert r.solver.converged is True and r.species == expected["species"]
    assert set(r) == set(expected)
    with pytest.raises(AttributeError):
        r.no_such_output  # noqa: B018


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_batch_equals_single_calls(path):
    expected = cli_json(path)
    doc = enskog.load_input(path)
    mix = enskog.Mixture(doc["dimension"], doc["species"], doc["restitution"], doc.get("contact_model"))
    s = len(mix)
    rng = np.random.default_rng(11)
    n = 24
    phi = rng.uniform(0.0, 0.35 / s, size=(n, s))
    temperature = doc["temperature"] * rng.uniform(0.5, 2.0, size=n)
    phi[5] = 0.0  # no particles: invalid
    phi[7, 0] = 0.99  # φ ≥ 1: invalid
    temperature[9] = -1.0  # invalid
    # Fortran order: read in place through strides.
    res = enskog.evaluate_batch(mix, volume_fraction=np.asfortranarray(phi), temperature=temperature, threads=2)
    assert res["status"].dtype == np.int32 and res["status"].shape == (n,)
    bad = {5, 7, 9}
    for k in range(n):
        if k in bad:
            assert res["status"][k] == enskog.Status.INVALID_INPUT
            assert np.isnan(res["pressure"][k]) and np.isnan(res["mutual_diffusion"][k]).all()
            with pytest.raises(enskog.InvalidInputError) as e:
                enskog.evaluate(mix, volume_fraction=phi[k], temperature=temperature[k])
            assert res.messages[k].endswith(str(e.value)), (res.messages[k], str(e.value))
            continue
        assert res["status"][k] == enskog.Status.OK
        one = enskog.evaluate(mix, volume_fraction=phi[k], temperature=temperature[k])
        for key in enskog.RECORD_KEYS:
            np.testing.assert_array_equal(res[key][k], one[key], err_msg=key)
    # The example's own state in a batch: the CLI's values.
    own = enskog.evaluate_batch(mix, number_density=[expected["number_density"]], temperature=doc["temperature"])
    for key in enskog.RECORD_KEYS:
        np.testing.assert_array_equal(own[key][0], expected[key], err_msg=key)
    assert res.values.shape == (n, 6 + 2 * s + 4 * s * s)
    assert set(res.messages) == bad
    # Thread count, C order and one thread: bit for bit the same.
    again = enskog.evaluate_batch(mix, volume_fraction=phi, temperature=temperature, threads=1)
    np.testing.assert_array_equal(again.values, res.values)
    np.testing.assert_array_equal(again.status, res.status)


def test_batch_per_state_mechanics_and_number_density():
    mix = enskog.Mixture(3, [{"mass": 1.0, "diameter": 1.0}, {"mass": 2.0, "diameter": 1.5}], 0.9)
    rng = np.random.default_rng(3)
    n = 10
    nd = rng.uniform(0.01, 0.05, size=(n, 2))
    mass = rng.uniform(0.5, 5.0, size=(n, 2))
    diameter = rng.uniform(0.8, 1.6, size=(n, 2))
    alpha = rng.uniform(0.6, 1.0, size=n)
    res = enskog.evaluate_batch(
        mix, number_density=nd, temperature=1.5, mass=mass, diameter=diameter, restitution=alpha
    )
    assert res.ok.all(), res.messages
    for k in range(n):
        mk = enskog.Mixture(
            3, [{"mass": mass[k, i], "diameter": diameter[k, i]} for i in range(2)], float(alpha[k])
        )
        one = enskog.evaluate(mk, number_density=nd[k], temperature=1.5)
        for key in enskog.RECORD_KEYS:
            np.testing.assert_array_equal(res[key][k], one[key], err_msg=key)
    # Warm start: the solutions are written back, and a warm-started batch gives the same results.
    warm = np.ones((n, 2))
    res2 = enskog.evaluate_batch(
        mix, number_density=nd, temperature=1.5, mass=mass, diameter=diameter, restitution=alpha, warm_start=warm
    )
    np.testing.assert_array_equal(warm, res["temperature_ratios"])
    np.testing.assert_allclose(res2.values, res.values, rtol=1e-10)


def cli_error(doc):
    code, _, err = cli(json.dumps(doc))
    assert err.startswith("error: <stdin>: "), err
    return code, err.strip().splitlines()[0].removeprefix("error: <stdin>: ")


BINARY = {"dimension": 3, "temperature": 1.0, "restitution": 0.9}


@pytest.mark.parametrize(
    "doc",
    [
        {**BINARY, "restitution": 1.5, "species": [{"mass": 1, "diameter": 1, "volume_fraction": 0.1}]},
        {
            **BINARY,
            "restitution": [[0.9, 0.8]],
            "species": [{"mass": 1, "diameter": 1, "volume_fraction": 0.1}] * 2,
        },
        {
            **BINARY,
            "restitution": [[0.9, 0.8], [0.7, 0.9]],
            "species": [{"mass": 1, "diameter": 1, "volume_fraction": 0.1}] * 2,
        },
        {**BINARY, "species": [{"mass": 1, "diameter": 1, "volume_fraction": 0.7}] * 2},
        {**BINARY, "species": [{"mass": -1, "diameter": 1, "volume_fraction": 0.1}]},
        {**BINARY, "temperature": 0, "species": [{"mass": 1, "diameter": 1, "volume_fraction": 0.1}]},
        {**BINARY, "species": [{"mass": 1, "diameter": 1, "number_density": 0.0}]},
        {**BINARY, "species": [{"mass": 1, "diameter": 1, "volume_fraction": 0.1, "number_density": 0.1}]},
        {**BINARY, "contact_model": "jenkins_mancini", "species": [{"mass": 1, "diameter": 1, "volume_fraction": 0.1}]},
    ],
    ids=["alpha", "shape", "asymmetric", "packing", "mass", "temperature", "empty", "both-densities", "model"],
)
def test_invalid_input_raises_value_error_with_the_cli_message(doc):
    code, message = cli_error(doc)
    assert code == 2
    with pytest.raises(enskog.InvalidInputError) as e:
        enskog.evaluate(doc)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == message


def test_not_converged_raises_runtime_error_with_the_solver_report():
    doc = {
        "dimension": 3,
        "temperature": 1,
        "restitution": 0.01,
        "species": [
            {"mass": 1, "diameter": 1, "volume_fraction": 0.2},
            {"mass": 1e300, "diameter": 100, "volume_fraction": 0.2},
        ],
    }
    code, message = cli_error(doc)
    assert code == 1
    with pytest.raises(enskog.NotConvergedError) as e:
        enskog.evaluate(doc)
    assert isinstance(e.value, RuntimeError) and isinstance(e.value, enskog.SolverError)
    assert str(e.value) == message
    assert message.startswith("homogeneous cooling state not converged: method ")
    # In a batch the state's status says so, and the others are evaluated.
    mix = enskog.Mixture(3, doc["species"], 0.01)
    mass = [[1.0, 1e300], [1.0, 2.0]]
    diameter = [[1.0, 100.0], [1.0, 1.0]]
    res = enskog.evaluate_batch(
        mix, volume_fraction=[[0.2, 0.2], [0.2, 0.2]], temperature=1.0, mass=mass, diameter=diameter
    )
    assert res.status.tolist() == [enskog.Status.NOT_CONVERGED, enskog.Status.OK]
    assert res.messages[0] == message


def test_other_bad_arguments():
    with pytest.raises(enskog.InvalidInputError, match="dimension must be 2 or 3, got 4"):
        enskog.Mixture(4, [{"mass": 1, "diameter": 1}], 0.9)
    with pytest.raises(enskog.InvalidInputError, match="unknown field `units`"):
        enskog.evaluate(units="si", **{**BINARY, "species": [{"mass": 1, "diameter": 1, "volume_fraction": 0.1}]})
    mix = enskog.Mixture(3, [{"mass": 1, "diameter": 1}, {"mass": 2, "diameter": 1}], 0.9)
    with pytest.raises(enskog.InvalidInputError, match="wrong shape"):
        enskog.evaluate_batch(mix, volume_fraction=np.zeros((4, 3)), temperature=1.0)
    with pytest.raises(enskog.InvalidInputError, match="temperature has the wrong shape"):
        enskog.evaluate_batch(mix, volume_fraction=np.full((4, 2), 0.1), temperature=np.ones(3))
    with pytest.raises(enskog.InvalidInputError, match="volume_fraction has the wrong shape"):
        enskog.evaluate(mix, volume_fraction=[0.1], temperature=1.0)
    with pytest.raises(TypeError):
        enskog.evaluate(mix, volume_fraction=[0.1, 0.1], number_density=[1, 1], temperature=1.0)
    with pytest.raises(enskog.InvalidInputError, match="contact_model"):
        enskog.Mixture(3, [{"mass": 1, "diameter": 1}], 0.9, contact_model="nope")


def test_mixture_pickles_and_reports_itself():
    mix = enskog.Mixture(2, [{"name": "a", "mass": 1, "diameter": 1}, {"mass": 4, "diameter": 2}], [[1, 0.8], [0.8, 0.7]])
    back = pickle.loads(pickle.dumps(mix))
    assert back.names == ["a", "S2"] and back.dimension == 2 and back.contact_model == "jenkins_mancini"
    np.testing.assert_array_equal(back.restitution, [[1, 0.8], [0.8, 0.7]])
    a = enskog.evaluate(mix, volume_fraction=[0.1, 0.2], temperature=1.0)
    b = enskog.evaluate(back, volume_fraction=[0.1, 0.2], temperature=1.0)
    assert a.to_dict() == b.to_dict()
    assert [k for k, _, _ in mix.layout] == list(enskog.RECORD_KEYS)


def test_gil_is_released_during_a_batch():
    mix = enskog.Mixture(
        3,
        [{"mass": 1, "diameter": 1}, {"mass": 3, "diameter": 1.4}, {"mass": 9, "diameter": 2}],
        [[0.9, 0.8, 0.7], [0.8, 0.8, 0.7], [0.7, 0.7, 0.6]],
    )
    rng = np.random.default_rng(5)
    # A batch of about 0.5 s on one thread, sized from a timed probe (the closure's speed changes).
    probe = rng.uniform(0.0, 0.12, size=(20_000, 3))
    t0 = time.perf_counter()
    enskog.evaluate_batch(mix, volume_fraction=probe, temperature=1.0, threads=1)
    rate = len(probe) / (time.perf_counter() - t0)
    n = int(min(max(0.5 * rate, 20_000), 2_000_000))
    phi = rng.uniform(0.0, 0.12, size=(n, 3))
    window = {}

    def work():
        window["start"] = time.perf_counter()
        enskog.evaluate_batch(mix, volume_fraction=phi, temperature=1.0, threads=1)
        window["end"] = time.perf_counter()

    worker = threading.Thread(target=work)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())  # pure Python: runs only while the worker does not hold the GIL
        time.sleep(0)
    worker.join()
    start, end = window["start"], window["end"]
    inside = [t for t in ticks if start < t < end]
    assert end - start > 0.2, f"batch too short ({end - start:.3f} s) to show anything"
    # Progress throughout the batch: many ticks, and no gap longer than a fraction of the batch.
    assert len(inside) > 100
    gaps = np.diff([start, *inside, end])
    assert gaps.max() < 0.25 * (end - start), f"main thread stalled {gaps.max():.3f} s of {end - start:.3f} s"


def test_docstrings_run():
    result = doctest.testmod(enskog)
    assert result.attempted > 0 and result.failed == 0


def test_docstrings_name_the_equations():
    assert "seed Eqs. f.19–f.20" in enskog.Result.__doc__ and "spec §6" in enskog.Result.__doc__
    for f in (enskog.evaluate, enskog.evaluate_batch, enskog.Mixture):
        assert "Parameters\n    ----------" in f.__doc__


def test_plot_example_runs(tmp_path):
    p = subprocess.run(
        [sys.executable, str(PY_EXAMPLES / "plot_viscosity.py"), "-o", str(tmp_path / "eta.png")],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[0].startswith("alpha")
    elastic = next(line for line in lines if line.startswith("1.00"))
    assert all(float(x) > 0 for x in elastic.split()[1:])
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        assert "matplotlib is not installed" in p.stdout
    else:
        assert (tmp_path / "eta.png").stat().st_size > 0


def test_dask_example_on_a_local_cluster_of_two_workers():
    p = subprocess.run(
        [sys.executable, str(PY_EXAMPLES / "dask_sweep.py"), "--workers", "2", "--states", "2000", "--chunk", "250", "--check"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stdout + p.stderr
    assert "on 2 workers: 2000 ok, 0 failed" in p.stdout
    assert "check against a local evaluate_batch: identical" in p.stdout
