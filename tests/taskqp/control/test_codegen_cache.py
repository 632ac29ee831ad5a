"""The compiled cache under faults: truncated, foreign and forged entries, a hanging compiler,
concurrent builders. Every case must end in a correct answer (rebuilt or on the VM)."""

import json
import multiprocessing
import os
import stat

import casadi as ca
import numpy as np
import pytest

from taskqp.control import compile_function, find_compiler
from taskqp.control.codegen import sidecar_path, verify_entry

needs_compiler = pytest.mark.skipif(find_compiler() is None, reason="no C compiler on this machine")
X = np.array([0.3, -0.4])


def probe(scale: float = 2.0, name: str = "cache_fault_probe") -> ca.Function:
    x = ca.SX.sym("x", 2)
    return ca.Function(name, [x], [ca.sin(x) * scale])


def value(compiled) -> np.ndarray:
    return np.asarray(compiled(X)).ravel()


@pytest.fixture(scope="module")
def fresh():
    """Runs ``compile_function`` in a new process each call, as a later run would meet the cache
    (in this process the dynamic loader would hand back the library it already has open)."""
    with multiprocessing.get_context("spawn").Pool(1, maxtasksperchild=1) as pool:
        yield lambda cache, scale=2.0: pool.apply(_compile_in_child, (str(cache), scale))


def _compile_in_child(cache: str, scale: float) -> tuple[str, list[float], str]:
    import logging

    records = []
    handler = logging.Handler()
    handler.emit = lambda record: records.append(record.getMessage())
    logging.getLogger("taskqp.control.codegen").addHandler(handler)
    result = compile_function(probe(scale), cache=cache)
    return result.backend, value(result).tolist(), "\n".join(records)


def replace_bytes(path, data: bytes) -> None:
    """Put other bytes at ``path`` as a new file: the library this process has mapped stays intact
    (rewriting a mapped library in place would crash this very process, not the code under test)."""
    temporary = path.with_name(path.name + ".new")
    temporary.write_bytes(data)
    os.replace(temporary, path)


@needs_compiler
def test_a_truncated_library_is_rebuilt(tmp_path, fresh):
    """A cache entry cut short is detected by its hash and rebuilt; the answer is right."""
    first = compile_function(probe(), cache=tmp_path)
    data = first.library.read_bytes()
    replace_bytes(first.library, data[: len(data) // 3])
    assert verify_entry(first.library, first.digest) is not None
    backend, numbers, logged = fresh(tmp_path)
    assert backend == "compiled" and "rebuilding" in logged
    assert verify_entry(first.library, first.digest) is None
    np.testing.assert_allclose(numbers, 2.0 * np.sin(X), atol=1e-14)


@needs_compiler
def test_a_foreign_library_under_the_entry_name_is_rebuilt(tmp_path, fresh):
    """Another expression's library copied over an entry is refused and rebuilt."""
    mine = compile_function(probe(2.0), cache=tmp_path)
    other = compile_function(probe(5.0), cache=tmp_path / "other")
    replace_bytes(mine.library, other.library.read_bytes())
    backend, numbers, logged = fresh(tmp_path)
    assert backend == "compiled" and "differ from the recorded hash" in logged
    np.testing.assert_allclose(numbers, 2.0 * np.sin(X), atol=1e-14)


@needs_compiler
def test_a_forged_sidecar_cannot_give_a_wrong_result(tmp_path, fresh):
    """A foreign library with a sidecar forged to match it fails the load-time check: VM, right answer."""
    mine = compile_function(probe(2.0), cache=tmp_path)
    other = compile_function(probe(5.0), cache=tmp_path / "other")
    replace_bytes(mine.library, other.library.read_bytes())
    record = json.loads(sidecar_path(mine.library).read_text())
    record["sha256"] = json.loads(sidecar_path(other.library).read_text())["sha256"]
    sidecar_path(mine.library).write_text(json.dumps(record))
    backend, numbers, logged = fresh(tmp_path)
    assert backend == "vm" and "disagrees" in logged
    np.testing.assert_allclose(numbers, 2.0 * np.sin(X), atol=1e-14)


@needs_compiler
def test_garbage_and_a_missing_sidecar_are_rebuilt(tmp_path, fresh):
    """Random bytes as the library, or a library with no sidecar (an interrupted build), are rebuilt."""
    first = compile_function(probe(), cache=tmp_path)
    replace_bytes(first.library, os.urandom(4096))
    assert fresh(tmp_path)[0] == "compiled"
    sidecar_path(first.library).unlink()
    backend, numbers, logged = fresh(tmp_path)
    assert backend == "compiled" and "no sidecar" in logged
    assert verify_entry(first.library, first.digest) is None
    np.testing.assert_allclose(numbers, 2.0 * np.sin(X), atol=1e-14)


def test_a_hanging_compiler_is_killed_and_the_vm_answers(tmp_path, monkeypatch, caplog):
    """A compiler that never returns (it forks a sleeping child) is killed after the timeout."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    fake = bin_dir / "cc"
    fake.write_text("#!/bin/sh\nsleep 600 &\nsleep 600\n")
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    monkeypatch.setenv("CC", "cc")
    monkeypatch.setenv("TASKQP_CC_TIMEOUT", "0.5")
    result = compile_function(probe(), cache=tmp_path / "cache")
    assert result.backend == "vm" and "was killed" in caplog.text
    np.testing.assert_allclose(value(result), 2.0 * np.sin(X), atol=1e-14)
    assert not list((tmp_path / "cache").glob("*.so"))


def _build_in_child(cache: str) -> tuple[str, list[float]]:
    result = compile_function(probe(3.0, "cache_race_probe"), cache=cache)
    return result.backend, value(result).tolist()


@needs_compiler
def test_concurrent_builders_share_one_entry(tmp_path):
    """Four processes building one entry at once all get the compiled, correct function."""
    with multiprocessing.get_context("spawn").Pool(4) as pool:
        results = pool.map(_build_in_child, [str(tmp_path)] * 4)
    for backend, numbers in results:
        assert backend == "compiled"
        np.testing.assert_allclose(numbers, 3.0 * np.sin(X), atol=1e-14)
    assert len(list(tmp_path.glob("*.so"))) == 1 and len(list(tmp_path.glob("*.json"))) == 1
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
