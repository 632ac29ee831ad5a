"""CasADi functions to C, compiled with the system C compiler, cached on disk, loaded back.

``compile_function(f)`` generates C for ``f`` (``casadi.CodeGenerator``), hashes the source
together with the compiler command, and reuses ``<cache>/<name>_<hash>.so`` when present;
otherwise it compiles (``cc -O3 -fPIC -shared``) into a temporary file and renames it into
place (safe when several processes compile at once). The library is loaded with
``casadi.external``. Without a compiler, or if compilation fails, the CasADi virtual machine
evaluates ``f`` itself: same numbers, slower, and the returned backend says so.

Cache directory: ``$TASKQP_CACHE_DIR``, else ``$XDG_CACHE_HOME/taskqp``, else ``~/.cache/taskqp``.
Compiler: ``$CC``, else the first of ``cc``, ``gcc``, ``clang`` on PATH.
"""

from __future__ import annotations

import hashlib
import logging
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

from robots.errors import TaskqpError

log = logging.getLogger(__name__)

FLAGS = ("-O3", "-fPIC", "-shared")
#: ``compiler=AUTO`` finds one; ``compiler=None`` forces the virtual machine.
AUTO = "auto"


@dataclass(frozen=True)
class CompiledFunction:
    """A callable CasADi function and how it runs: ``backend`` is ``"compiled"`` or ``"vm"``."""

    function: ca.Function
    backend: str
    digest: str
    library: Path | None = None

    def __call__(self, *args):
        return self.function(*args)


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


def c_source(function: ca.Function) -> str:
    """The generated C code of ``function`` (no header, no main)."""
    generator = ca.CodeGenerator(f"{function.name()}.c", {"with_header": False})
    generator.add(function)
    return generator.dump()


def compile_function(
    function: ca.Function, *, cache: Path | str | None = None, compiler: str | None = AUTO
) -> CompiledFunction:
    """Compile ``function`` (or fetch it from the cache) and load it; the VM when no compiler."""
    if not isinstance(function, ca.Function):
        raise TaskqpError(f"compile_function needs a casadi.Function, got {type(function).__name__}")
    source = c_source(function)
    cc = find_compiler() if compiler == AUTO else compiler
    digest = hashlib.sha256(
        "\n".join((source, ca.CasadiMeta.version(), cc or "vm", *FLAGS)).encode()
    ).hexdigest()[:20]
    if cc is None:
        if compiler == AUTO:
            log.warning("no C compiler found: %s runs on the CasADi virtual machine", function.name())
        return CompiledFunction(function, "vm", digest)
    directory = Path(cache) if cache is not None else cache_dir()
    library = directory / f"{function.name()}_{digest}.so"
    if not library.exists():
        try:
            _build(source, library, cc)
        except (OSError, subprocess.CalledProcessError) as err:
            detail = getattr(err, "stderr", "") or err
            log.warning(
                "compiling %s failed (%s): using the CasADi virtual machine",
                function.name(),
                str(detail)[:500],
            )
            return CompiledFunction(function, "vm", digest)
    return CompiledFunction(ca.external(function.name(), str(library)), "compiled", digest, library)


def _build(source: str, library: Path, cc: str) -> None:
    library.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=library.parent) as work:
        c_file = Path(work) / f"{library.stem}.c"
        c_file.write_text(source)
        built = Path(work) / library.name
        subprocess.run(
            [cc, *FLAGS, str(c_file), "-o", str(built), "-lm"], check=True, capture_output=True, text=True
        )
        os.replace(built, library)
    log.info("compiled %s", library)
