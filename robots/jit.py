"""numba for the compiled kernels of every layer: one import, one cache folder, one switch.

``njit(function)`` compiles with ``cache=True`` (machine code written next to the module in
``__pycache__``, or under ``$TASKQP_CACHE_DIR/numba`` when that is set: numba's
``NUMBA_CACHE_DIR``, set here before numba is imported unless already set) and returns the
plain Python function when numba is missing, so the kernels stay callable (slowly) and the
Python reference paths stay usable. ``TASKQP_COMPILED=0`` in the environment turns the compiled
paths off by default (:data:`COMPILED_BY_DEFAULT`).

Stale caches: numba keys a function's cached machine code on its own source file only, but a
kernel inlines the kernels it calls from other files (the tree search the level kernel, the
IK-check loop both). Here every taskqp kernel's cache key also holds :data:`SOURCES_DIGEST`, a
digest of every kernel source file of robots/, tasks/ and taskqp/ (those that contain
``njit``), so editing any kernel recompiles its callers instead of loading stale code. Import
this module before numba compiles anything (``kernels.py`` does).
"""

from __future__ import annotations

import hashlib
import logging
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

if os.environ.get("TASKQP_CACHE_DIR") and not os.environ.get("NUMBA_CACHE_DIR"):
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(os.environ["TASKQP_CACHE_DIR"], "numba")

try:
    import numba
except ImportError:  # pragma: no cover - numba is a dependency; the Python paths stay usable
    numba = None  # type: ignore[assignment]

F = TypeVar("F", bound=Callable[..., Any])

_log = logging.getLogger(__name__)
#: The folder holding the robots, tasks and taskqp packages.
ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("robots", "tasks", "taskqp")


def kernel_sources_digest(root: Path = ROOT, packages: tuple[str, ...] = PACKAGES) -> str:
    """A digest of every kernel source file (a ``.py`` file containing ``njit``) of the packages.

    Args:
        root: the folder holding the packages.
        packages: the package folders to scan.

    Returns:
        16 hex digits; it changes when a kernel file is edited, added or removed.
    """
    digest = hashlib.sha256()
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            data = path.read_bytes()
            if b"njit" in data:
                digest.update(path.relative_to(root).as_posix().encode() + b"\0" + data)
    return digest.hexdigest()[:16]


SOURCES_DIGEST = kernel_sources_digest()


def _install_dependency_stamps() -> bool:
    """Append :data:`SOURCES_DIGEST` to the cache key (numba's source stamp) of every function
    defined under :data:`ROOT`'s packages; other libraries' numba caches are left as they are.

    Returns:
        False when this numba's caching internals are not the expected ones (then each
        function's cache is keyed on its own file only, numba's default).
    """
    try:
        from numba.core import caching

        impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # type: ignore[attr-defined]  # <0.68
        mixin = caching._SourceFileBackedLocatorMixin
    except (ImportError, AttributeError):  # pragma: no cover - other numba versions
        return False
    ours = tuple(str(ROOT / package) + os.sep for package in PACKAGES)

    def patched(base: type) -> type:
        def get_source_stamp(self):
            stamp = base.get_source_stamp(self)
            return (stamp, SOURCES_DIGEST) if str(self._py_file).startswith(ours) else stamp

        return type(f"Taskqp{base.__name__}", (base,), {"get_source_stamp": get_source_stamp})

    if not getattr(impl, "_taskqp_stamped", False):
        impl._locator_classes = [
            patched(cls) if isinstance(cls, type) and issubclass(cls, mixin) else cls
            for cls in impl._locator_classes
        ]
        impl._taskqp_stamped = True
    return True


if numba is not None and not _install_dependency_stamps():  # pragma: no cover
    _log.warning("numba's cache internals changed: a kernel's cache may survive edits of its callees")

#: Whether numba imports (the compiled paths can run at all).
AVAILABLE = numba is not None
#: Whether the compiled paths are on unless a caller says otherwise.
COMPILED_BY_DEFAULT = AVAILABLE and os.environ.get("TASKQP_COMPILED", "1") != "0"


def njit(function: F) -> F:
    """``numba.njit(cache=True, nogil=True)`` of ``function`` (no fastmath: IEEE results equal
    to the Python reference's formulas), or ``function`` itself without numba.

    Args:
        function: a function written in numba's subset of Python and numpy.

    Returns:
        The compiled dispatcher (or the function).
    """
    if numba is None:  # pragma: no cover
        return function
    return numba.njit(cache=True, fastmath=False, nogil=True)(function)  # type: ignore[return-value]


def _borrow_python(array: Any) -> Any:
    """Without numba: the array itself (there are no reference counts to save)."""
    return array


def _borrow_all_python(values: tuple) -> tuple:
    """Without numba: the tuple itself."""
    return values


def _keep_alive_python(value: Any) -> None:
    """Without numba: nothing."""


#: ``borrow(array)`` inside a compiled function: the same array (data, shape, strides) without
#: its owner (a NULL meminfo), so that its views and the calls taking it cost no atomic
#: reference counts (numba's ``NRT_incref`` / ``NRT_decref`` skip a NULL meminfo). Only for an
#: array whose owner outlives every use of the borrowed one: a caller's argument (held for the
#: call) or a local held by :func:`keep_alive` after the last use. Never return a borrowed
#: array or a view of one (copy it): Python would get memory nobody owns.
borrow: Callable[[Any], Any] = _borrow_python
#: ``borrow_all(values)``: the tuple with each of its arrays borrowed (:data:`borrow`'s rule for
#: every one), its other items as they are.
borrow_all: Callable[[tuple], tuple] = _borrow_all_python
#: ``keep_alive(owner)`` inside a compiled function: no operation, but ``owner`` (and every
#: array it holds) is not released before this point.
keep_alive: Callable[[Any], None] = _keep_alive_python

if numba is not None:
    from numba.core import cgutils, types
    from numba.extending import intrinsic

    def _ownerless(context, builder, array_type, value):
        """The array struct ``value`` with a NULL meminfo and parent."""
        proxy = cgutils.create_struct_proxy(array_type)(context, builder, value=value)
        proxy.meminfo = cgutils.get_null_value(proxy.meminfo.type)
        proxy.parent = cgutils.get_null_value(proxy.parent.type)
        return proxy._getvalue()

    @intrinsic
    def _borrow(typingctx, array):  # numba's intrinsic signature: (typing context, argument types)
        if not isinstance(array, types.Array):
            return None

        def codegen(context, builder, signature, args):
            return _ownerless(context, builder, array, args[0])

        return array(array), codegen

    @intrinsic
    def _borrow_all(typingctx, values):
        if not isinstance(values, types.BaseTuple):
            return None

        def codegen(context, builder, signature, args):
            items = []
            for i, item_type in enumerate(values.types):
                item = builder.extract_value(args[0], i)
                if isinstance(item_type, types.Array):
                    item = _ownerless(context, builder, item_type, item)
                else:  # the returned tuple holds a new reference to anything counted
                    context.nrt.incref(builder, item_type, item)
                items.append(item)
            return context.make_tuple(builder, values, items)

        return values(values), codegen

    @intrinsic
    def _keep_alive(typingctx, value):
        def codegen(context, builder, signature, args):
            return context.get_dummy_value()

        return types.none(value), codegen

    borrow, borrow_all, keep_alive = _borrow, _borrow_all, _keep_alive  # type: ignore[assignment]


__all__ = ["AVAILABLE", "COMPILED_BY_DEFAULT", "borrow", "borrow_all", "keep_alive", "njit"]
