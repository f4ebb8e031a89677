"""The output directory of a run: one writer at a time, and only the run's own files touched.

- **Lock.** :class:`OutputDir` takes an exclusive ``fcntl.flock`` on
  ``<dir>/.marl_ik_cpp.lock`` for as long as the run writes. A second process that
  wants to write there gets :class:`OutputBusy` (a RuntimeError naming the directory)
  at once instead of mixing its files with the first one's. The
  lock is per process and re-entrant: ``reproduce`` holds it and its experiments take
  it again. It goes with the process (also after a crash); the (empty) file stays.
- **Manifest.** ``<dir>/marl_ik_manifest.json`` lists every file that a run of
  marl_ik_cpp wrote there (with the kind of run that wrote it), and the identity of
  every finished experiment (what ``resume`` checks a finished run against). A file at
  a name that a run wants to write which the manifest does not list is not ours: the
  run refuses (:class:`ForeignFile`, a FileExistsError) before it writes anything, so
  a user's ``report.md`` or notes are never overwritten or deleted. ``reproduce``
  deletes exactly the files the manifest says an earlier ``reproduce`` wrote.
- **Atomic writes.** :func:`replace_atomically` writes a new file under a fresh
  temporary name (``.<name>.<pid>.<random>.tmp``, created with O_EXCL, so two writers
  never share one), fsyncs it and renames it over the target.
"""

from __future__ import annotations

import errno
import json
import logging
import os
import secrets
import threading
from pathlib import Path
from typing import Callable, Iterable, Mapping

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows: no lock
    fcntl = None  # type: ignore[assignment]

__all__ = ["ForeignFile", "LOCK_NAME", "MANIFEST_NAME", "OutputBusy", "OutputDir", "replace_atomically"]

LOCK_NAME = ".marl_ik_cpp.lock"
MANIFEST_NAME = "marl_ik_manifest.json"
_FORMAT = "marl_ik_cpp output manifest 1"

log = logging.getLogger("marl_ik_cpp.experiment")


class OutputBusy(RuntimeError):
    """Another process is writing to the output directory."""


class ForeignFile(FileExistsError):
    """A file that a run would write exists and was not written by marl_ik_cpp."""


def fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - e.g. Windows
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def temporary_path(path: Path) -> tuple[Path, int]:
    """A new file beside `path` under a name no other writer uses; returns it and its descriptor."""
    while True:
        tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
        try:
            return tmp, os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:  # pragma: no cover - a 32-bit collision
            continue


def replace_atomically(path: Path, write: Callable, *, binary: bool = False) -> None:
    """Writes `path` through write(f) into a fresh temporary file, fsyncs it, renames it over `path`."""
    path = Path(path)
    tmp, fd = temporary_path(path)
    try:
        with (os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", newline="")) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    fsync_dir(path.parent)


# --------------------------------------------------------------------------- the lock

_HELD: dict[str, list] = {}  # real path of a directory -> [lock file descriptor, depth, run]
_HELD_GUARD = threading.Lock()


def _acquire(directory: Path, run: str) -> tuple[str, str]:
    """Locks `directory` for this process; returns its key and the run that holds it (the
    outermost one: files that reproduce's experiments write are reproduce's)."""
    key = os.path.realpath(directory)
    with _HELD_GUARD:
        if key in _HELD:
            _HELD[key][1] += 1
            return key, _HELD[key][2]
        path = Path(key) / LOCK_NAME
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as e:
                os.close(fd)
                if e.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise
                raise OutputBusy(f"another marl_ik_cpp run is writing to {directory} (it holds {path}): wait "
                                 "for it to end, or choose another output directory") from None
        _HELD[key] = [fd, 1, run]
        return key, run


def _release(key: str) -> None:
    with _HELD_GUARD:
        entry = _HELD[key]
        entry[1] -= 1
        if entry[1] == 0:
            del _HELD[key]
            os.close(entry[0])  # closing the descriptor releases the flock


# --------------------------------------------------------------------------- the directory


class OutputDir:
    """An output directory, locked while the ``with`` block runs; `run` names the kind of run
    ("reproduce", "experiment", "plot") that the manifest records for the files it claims."""

    def __init__(self, path, run: str = "experiment") -> None:
        self.path = Path(path)
        self.run = run
        self._key: str | None = None

    def __enter__(self) -> "OutputDir":
        if self.path.exists() and not self.path.is_dir():
            raise NotADirectoryError(f"output directory {str(self.path)!r} exists and is not a directory")
        self.path.mkdir(parents=True, exist_ok=True)
        self._key, self.run = _acquire(self.path, self.run)
        try:
            self.manifest()  # a damaged manifest is refused before anything is written
        except BaseException:
            self.__exit__()
            raise
        return self

    def __exit__(self, *exc) -> None:
        if self._key is not None:
            _release(self._key)
            self._key = None

    # -- the manifest (read and written whole each time: nested users see each other's changes)

    @property
    def manifest_path(self) -> Path:
        return self.path / MANIFEST_NAME

    def manifest(self) -> dict:
        """The manifest: {"format", "files": {name: run}, "experiments": {name: identity}}."""
        p = self.manifest_path
        if not p.exists():
            return {"format": _FORMAT, "files": {}, "experiments": {}}
        try:
            doc = json.loads(p.read_text())
        except (OSError, ValueError) as e:
            raise ForeignFile(f"{p} is not a manifest of marl_ik_cpp ({e}): move it away or choose another "
                              "output directory") from None
        if not isinstance(doc, dict) or doc.get("format") != _FORMAT:
            raise ForeignFile(f"{p} is not a manifest of marl_ik_cpp: move it away or choose another output "
                              "directory")
        doc.setdefault("files", {})
        doc.setdefault("experiments", {})
        return doc

    def _save(self, doc: Mapping) -> None:
        replace_atomically(self.manifest_path, lambda f: f.write(json.dumps(doc, indent=1, sort_keys=True) + "\n"))

    def check(self, names: Iterable[str]) -> list[str]:
        """Raises ForeignFile for the first of `names` that exists but is not ours; returns those
        that exist (the earlier run's files that writing `names` will replace)."""
        files = self.manifest()["files"]
        existing = []
        for name in names:
            p = self.path / name
            if not (p.exists() or p.is_symlink()):
                continue
            if name not in files:
                raise ForeignFile(f"{p} exists and was not written by marl_ik_cpp (it is not in {MANIFEST_NAME}): "
                                  "move it away or choose another output directory; nothing was written")
            existing.append(name)
        return existing

    def claim(self, names: Iterable[str]) -> list[str]:
        """Checks `names` (see check), then records them as this run's files before they are
        written. Returns those that existed."""
        names = list(names)
        existing = self.check(names)
        doc = self.manifest()
        if any(doc["files"].get(n) != self.run for n in names):
            doc["files"].update({n: self.run for n in names})
            self._save(doc)
        return existing

    def files_of(self, run: str) -> list[str]:
        """The files the manifest lists as written by runs of kind `run`."""
        return sorted(n for n, r in self.manifest()["files"].items() if r == run)

    def remove(self, names: Iterable[str]) -> None:
        """Deletes these files of ours (listed in the manifest) and forgets them."""
        doc = self.manifest()
        for name in names:
            if name not in doc["files"]:
                raise ValueError(f"{name} is not a file of marl_ik_cpp in {self.path}")  # a bug, not user input
            (self.path / name).unlink(missing_ok=True)
            del doc["files"][name]
            if name.endswith(".json"):  # an experiment's result file: it is no longer finished
                doc["experiments"].pop(name[: -len(".json")], None)
        self._save(doc)

    # -- the finished experiments

    def experiment(self, name: str) -> dict | None:
        """The identity recorded when experiment `name` finished, or None."""
        return self.manifest()["experiments"].get(name)

    def set_experiment(self, name: str, identity: Mapping | None) -> None:
        doc = self.manifest()
        if identity is None:
            if doc["experiments"].pop(name, None) is None:
                return
        else:
            doc["experiments"][name] = dict(identity)
        self._save(doc)

    # -- timings

    def record_time(self, name: str, seconds: float, **extra) -> None:
        """Adds the wall time of `name` to timings.json (kept apart from the rows, so that
        the result files are identical between runs and backends)."""
        self.claim(["timings.json"])
        path = self.path / "timings.json"
        data = json.loads(path.read_text()) if path.is_file() else {}
        data[name] = {"wall_s": round(float(seconds), 3), **extra}
        replace_atomically(path, lambda f: f.write(json.dumps(data, indent=1, sort_keys=True)))

    def has_time(self, name: str) -> bool:
        try:
            return name in json.loads((self.path / "timings.json").read_text())
        except (OSError, ValueError):
            return False


def record_time(out_dir, name: str, seconds: float, **extra) -> None:
    """Adds the wall time of `name` to <out_dir>/timings.json (kept apart from the rows,
    so the result files are identical between runs and backends)."""
    with OutputDir(out_dir) as out:
        out.record_time(name, seconds, **extra)


def has_time(out_dir, name: str) -> bool:
    """Whether <out_dir>/timings.json has a wall time for `name`."""
    return OutputDir(out_dir).has_time(name)


def say_replaced(directory: Path, names: list[str]) -> None:
    """Logs (warning level: shown on stderr by default) that these files of an earlier run are replaced."""
    if names:
        shown = ", ".join(names[:6]) + (f" and {len(names) - 6} more" if len(names) > 6 else "")
        log.warning(f"{directory}: replacing {len(names)} file(s) of an earlier run: {shown}")
