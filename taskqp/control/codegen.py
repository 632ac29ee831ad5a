"""CasADi functions to C, compiled with the system C compiler, cached on disk, loaded back.

``compile_function(f)`` generates C for ``f`` (``casadi.CodeGenerator``) and hashes the source
together with the CasADi version, the compiler and its flags: that digest names the cache entry
``<cache>/<name>_<digest>.so``. Beside it a sidecar ``<name>_<digest>.json`` records the digest
and the SHA-256 of the library's bytes; it is written last, so an entry without a matching
sidecar is incomplete. Before use an entry is verified (sidecar present and parseable, same
digest, library bytes hashing to the recorded value); a truncated, foreign or mismatched entry
is rebuilt, never loaded. Libraries and sidecars are written to temporary files and renamed into
place (``os.replace``), and concurrent builders of one entry take turns on a lock file, so
several processes may share a cache. The compiler runs with a timeout (``$TASKQP_CC_TIMEOUT``
seconds, default 120) and its whole process group is killed when it overruns.

A freshly loaded library is evaluated once beside the CasADi virtual machine on a seeded input;
if the two disagree the library is discarded. Without a compiler, or when compiling, loading or
that check fails, the virtual machine evaluates ``f`` itself (same numbers, slower), with a
warning, and the returned backend says so.

Cache directory: ``$TASKQP_CACHE_DIR``, else ``$XDG_CACHE_HOME/taskqp``, else ``~/.cache/taskqp``.
Compiler: ``$CC``, else the first of ``cc``, ``gcc``, ``clang`` on PATH.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import logging
import os
import shutil
import signal
import subprocess
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from robots.errors import TaskqpError
from robots.validation import as_scalar

log = logging.getLogger(__name__)

FLAGS = ("-O3", "-fPIC", "-shared")
#: ``compiler=AUTO`` finds one; ``compiler=None`` forces the virtual machine.
AUTO = "auto"
#: Seconds a compilation may take before it is killed (``$TASKQP_CC_TIMEOUT`` overrides it).
DEFAULT_COMPILE_TIMEOUT = 120.0
#: Relative agreement required between a freshly loaded library and the virtual machine.
SELF_CHECK_TOLERANCE = 1e-9
SIDECAR_FORMAT = 1
CASADI_VERSION = str(ca.CasadiMeta.version())


@dataclass(frozen=True)
class CompiledFunction:
    """A callable CasADi function and how it runs: ``backend`` is ``"compiled"`` or ``"vm"``."""

    function: ca.Function
    backend: str
    digest: str
    library: Path | None = None

    def __call__(self, *args):
        return self.function(*args)


class CompileError(TaskqpError):
    """The compiler failed, overran its timeout, or produced a library that does not check out."""


def cache_dir() -> Path:
    """Where compiled libraries are kept (see the module docstring)."""
    if os.environ.get("TASKQP_CACHE_DIR"):
        return Path(os.environ["TASKQP_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "taskqp"


def find_compiler() -> str | None:
    """The C compiler to use, or None when there is none."""
    if os.environ.get("CC"):
        return shutil.which(os.environ["CC"]) or None
    for name in ("cc", "gcc", "clang"):
        found = shutil.which(name)
        if found:
            return found
    return None


def compile_timeout() -> float:
    """Seconds a compilation may take: ``$TASKQP_CC_TIMEOUT`` or :data:`DEFAULT_COMPILE_TIMEOUT`."""
    raw = os.environ.get("TASKQP_CC_TIMEOUT")
    if not raw:
        return DEFAULT_COMPILE_TIMEOUT
    try:
        seconds = float(raw)
    except ValueError:
        raise TaskqpError(f"TASKQP_CC_TIMEOUT must be a number of seconds > 0, got {raw!r}") from None
    return as_scalar(seconds, "TASKQP_CC_TIMEOUT", positive=True)


def c_source(function: ca.Function) -> str:
    """The generated C code of ``function`` (no header, no main)."""
    generator = ca.CodeGenerator(f"{function.name()}.c", {"with_header": False})
    generator.add(function)
    return generator.dump()


def file_sha256(path: Path) -> str:
    """SHA-256 of a file's bytes (hex)."""
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def compile_function(
    function: ca.Function,
    *,
    cache: Path | str | None = None,
    compiler: str | None = AUTO,
    timeout: float | None = None,
) -> CompiledFunction:
    """Compile ``function`` (or fetch its verified cache entry) and load it; the VM otherwise.

    Args:
        function: the CasADi function.
        cache: cache directory (default :func:`cache_dir`).
        compiler: a compiler path, ``AUTO`` to find one, ``None`` for the virtual machine.
        timeout: seconds the compiler may run (default :func:`compile_timeout`).

    Returns:
        The callable and its backend (``"compiled"``, or ``"vm"`` after a warning when the
        compiled path was unavailable).
    """
    if not isinstance(function, ca.Function):
        raise TaskqpError(f"compile_function needs a casadi.Function, got {type(function).__name__}")
    timeout = compile_timeout() if timeout is None else as_scalar(timeout, "timeout", positive=True)
    source = c_source(function)
    cc = find_compiler() if compiler == AUTO else compiler
    digest = hashlib.sha256("\n".join((source, CASADI_VERSION, cc or "vm", *FLAGS)).encode()).hexdigest()[:20]
    if cc is None:
        if compiler == AUTO:
            log.warning("no C compiler found: %s runs on the CasADi virtual machine", function.name())
        return CompiledFunction(function, "vm", digest)
    library = (Path(cache) if cache is not None else cache_dir()) / f"{function.name()}_{digest}.so"
    try:
        library.parent.mkdir(parents=True, exist_ok=True)
        with _entry_lock(library):
            problem = verify_entry(library, digest)
            if problem is not None:
                if problem != "absent":
                    log.warning("cache entry %s is unusable (%s): rebuilding it", library.name, problem)
                _build(source, library, cc, digest, timeout)
        loaded = ca.external(function.name(), str(library))
        _self_check(function, loaded)
    except (OSError, RuntimeError, subprocess.SubprocessError, CompileError) as err:
        log.warning(
            "compiled %s unavailable (%s): using the CasADi virtual machine", function.name(), str(err)[:500]
        )
        return CompiledFunction(function, "vm", digest)
    return CompiledFunction(loaded, "compiled", digest, library)


def sidecar_path(library: Path) -> Path:
    """The sidecar of a cache entry: ``<name>_<digest>.json`` beside the library."""
    return library.with_suffix(".json")


def verify_entry(library: Path, digest: str) -> str | None:
    """None when the cache entry is complete and intact, else what is wrong with it."""
    sidecar = sidecar_path(library)
    if not library.exists() and not sidecar.exists():
        return "absent"
    try:
        record = json.loads(sidecar.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return "no sidecar: an interrupted or foreign build"
    except (OSError, UnicodeDecodeError, ValueError) as err:
        return f"unreadable sidecar: {err}"
    if not isinstance(record, dict) or record.get("format") != SIDECAR_FORMAT:
        return "sidecar of an unknown format"
    if record.get("digest") != digest:
        return "sidecar of another expression"
    try:
        actual = file_sha256(library)
    except OSError as err:
        return f"library unreadable: {err}"
    if actual != record.get("sha256"):
        return "library bytes differ from the recorded hash (truncated or replaced)"
    return None


@contextlib.contextmanager
def _entry_lock(library: Path) -> Iterator[None]:
    """One builder of a cache entry at a time (an advisory lock on ``<entry>.lock``)."""
    with open(library.with_suffix(".lock"), "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _atomic_write(path: Path, data: bytes) -> None:
    fd, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


def _run_compiler(command: list[str], timeout: float) -> None:
    """Run the compiler in its own process group; kill the whole group when it overruns."""
    process = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        _, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        raise CompileError(f"the compiler ran longer than {timeout:g} s and was killed") from None
    except BaseException:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        raise
    if process.returncode != 0:
        raise CompileError(f"the compiler exited with status {process.returncode}: {stderr.strip()[:400]}")


def _build(source: str, library: Path, cc: str, digest: str, timeout: float) -> None:
    """Compile into a temporary directory, then rename the library and write its sidecar last."""
    sidecar = sidecar_path(library)
    with contextlib.suppress(FileNotFoundError):
        sidecar.unlink()  # the entry is incomplete until the new sidecar lands
    with tempfile.TemporaryDirectory(dir=library.parent, prefix=".build-") as work:
        c_file = Path(work) / f"{library.stem}.c"
        c_file.write_text(source)
        built = Path(work) / library.name
        _run_compiler([cc, *FLAGS, str(c_file), "-o", str(built), "-lm"], timeout)
        if not built.is_file() or built.stat().st_size == 0:
            raise CompileError("the compiler reported success but wrote no library")
        content_hash = file_sha256(built)
        os.replace(built, library)
    record = {"format": SIDECAR_FORMAT, "digest": digest, "sha256": content_hash, "casadi": CASADI_VERSION}
    _atomic_write(sidecar, (json.dumps(record, indent=1) + "\n").encode())
    log.info("compiled %s", library)


def _self_check(reference: ca.Function, loaded: ca.Function) -> None:
    """Evaluate the loaded library and the VM on one seeded input; they must agree."""
    if loaded.n_in() != reference.n_in() or loaded.n_out() != reference.n_out():
        raise CompileError("the loaded library has another signature than the expression")
    rng = np.random.default_rng(0)
    inputs = []
    for i in range(reference.n_in()):
        if loaded.size_in(i) != reference.size_in(i):
            raise CompileError(f"input {i} of the loaded library has another shape")
        inputs.append(0.1 * rng.standard_normal(reference.size_in(i)))
    expected, actual = reference.call(inputs), loaded.call(inputs)
    for want_dm, got_dm in zip(expected, actual):
        want, got = np.asarray(want_dm, dtype=float), np.asarray(got_dm, dtype=float)
        scale = max(1.0, float(np.nanmax(np.abs(want), initial=0.0)))
        if want.shape != got.shape or not np.allclose(
            got, want, rtol=0.0, atol=SELF_CHECK_TOLERANCE * scale, equal_nan=True
        ):
            raise CompileError("the loaded library disagrees with the expression on a check input")
