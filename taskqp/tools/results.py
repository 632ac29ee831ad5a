"""Result folders that never mix runs: a run writes into a fresh staging folder beside its
destination and moves it into place only when complete.

``<root>/<name>/`` is always one whole run. A new run stages in ``<root>/.<name>.staging-XXXX/``;
when it completes, under a lock on ``<root>/.<name>.lock`` (so concurrent runs into one root
take turns), the current ``<root>/<name>/`` becomes ``<root>/<name>.previous/`` (replacing an
older one) and the staged folder is renamed to ``<root>/<name>/``. A run that fails or is
interrupted removes its staging folder and leaves the published one untouched. Campaign journals
(resumable, see :mod:`taskqp.tools.campaign`) live in ``<root>/.journals/`` until their run
completes, when they move into the run's folder.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

from taskqp.errors import TaskqpError

PREVIOUS_SUFFIX = ".previous"
JOURNALS = ".journals"


def check_writable(root: Path) -> Path:
    """Create ``root`` if needed and check a file can be written there; TaskqpError otherwise."""
    root = Path(root)
    try:
        root.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=root, prefix=".write-check-"):
            pass
    except OSError as err:
        raise TaskqpError(f"--out {root} is not a writable directory ({err.strerror or err})") from None
    return root


class ResultFolder:
    """A staging folder for one run of ``name`` under ``root``; :meth:`publish` moves it into place."""

    def __init__(self, root: Path, name: str) -> None:
        self.root = check_writable(root)
        self.name = name
        self.final = self.root / name
        self.previous = self.root / f"{name}{PREVIOUS_SUFFIX}"
        self.journal_dir = self.root / JOURNALS
        self.staging = Path(tempfile.mkdtemp(dir=self.root, prefix=f".{name}.staging-"))

    def own_files(self, pattern: str = "*") -> list[Path]:
        """Files this run wrote (in the staging folder), sorted."""
        return sorted(p for p in self.staging.glob(pattern) if p.is_file())

    def publish(self, summary: dict, journals: list[Path]) -> Path | None:
        """Write ``summary.json`` last, move the journals in, swap the folder into place.

        Returns:
            Where the replaced run now is (``<name>.previous``), or None when there was none.
        """
        for journal in journals:
            if journal.exists():
                os.replace(journal, self.staging / journal.name)
        with _locked(self.root / f".{self.name}.lock"):
            replaced = None
            if self.final.exists():
                replaced = self.previous
                summary = {**summary, "replaced": _describe(self.final, self.previous)}
            _write_json(self.staging / "summary.json", summary)
            if replaced is not None:
                if self.previous.exists():
                    shutil.rmtree(self.previous)
                os.replace(self.final, self.previous)
            os.replace(self.staging, self.final)
        return replaced

    def discard(self) -> None:
        """Remove the staging folder (a failed or interrupted run)."""
        shutil.rmtree(self.staging, ignore_errors=True)

    def published_path(self, path: Path) -> Path:
        """Where a file of the staging folder lives once published."""
        return self.final / Path(path).relative_to(self.staging)


def _describe(final: Path, previous: Path) -> dict:
    record: dict = {"kept_as": str(previous)}
    with contextlib.suppress(OSError, ValueError):
        old = json.loads((final / "summary.json").read_text(encoding="utf-8"))
        record.update({k: old[k] for k in ("started_utc", "options") if k in old})
    return record


def _write_json(path: Path, document: dict) -> None:
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")
    os.replace(temporary, path)


@contextlib.contextmanager
def _locked(path: Path) -> Iterator[None]:
    with open(path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
