"""The crash-safe result files of one experiment, written row by row in bounded memory.

- ``<name>.csv`` gets each row as soon as it and every earlier row are done (the
  backends hand rows on in task order), flushed at once and fsync'ed at least once a
  second, so that a crash or Ctrl-C loses only the solves in progress.
- ``<name>.partial.jsonl``, the journal, gets the same rows as JSON lines, with their
  per-episode histories (which the CSV leaves out). Its first line identifies the
  experiment: kind, version, number of solves, the content fingerprints of the robots
  (``Robot.fingerprint``: a changed URDF file is another robot even under the same
  path) and a SHA-256 fingerprint of every task's labels, seed, target, robot and config.
- ``<name>.json`` (the summary, then the rows) is written once the experiment is
  complete, by streaming the journal's rows after the summary; the journal is then
  removed and the experiment's identity recorded in the directory's manifest.

With ``resume=True`` the files an earlier, interrupted run left are checked against
this experiment (else :class:`ResumeMismatch`, a ValueError, and nothing is changed),
a truncated last line is dropped, and the rows both files confirm are kept: the final
files are byte-identical to an uninterrupted run's. Nothing here holds more than a row
at a time.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import time
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping

from .. import __version__
from ..rows import parse_value
from .output import OutputDir, replace_atomically, say_replaced, temporary_path
from .tasks import TaskList

__all__ = ["FSYNC_SECONDS", "JOURNAL_SUFFIX", "ResultFile", "ResumeMismatch", "iter_json_rows", "parse_value"]

#: The journal beside a result CSV while its experiment runs.
JOURNAL_SUFFIX = ".partial.jsonl"
#: The result files are fsync'ed at least this often [s] while rows come in (and at the end).
FSYNC_SECONDS = 1.0
_SEP = (",", ":")
# reused encoders: json.dumps with separators would make a new one for every value
_encode = json.JSONEncoder(separators=_SEP).encode
_encode_sorted = json.JSONEncoder(separators=_SEP, sort_keys=True).encode


class ResumeMismatch(ValueError):
    """resume=True found result files in out_dir that belong to another experiment."""


def _finite_float(v: Any) -> bool:
    return type(v) is float and math.isfinite(v)


def _field_value(column: str, text: str) -> Any:
    """A result field's value from its CSV cell: "status" and any cell that is not JSON (a
    text field such as a reason) as the text, else its JSON value. A row whose cells would
    not be written back the same, or that its journal does not confirm, is not resumed."""
    if column == "status":
        return text
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def csv_value(v: Any) -> str:
    """A CSV cell: strings as they are, anything else as JSON (floats in full precision)."""
    if isinstance(v, str):
        return v
    t = type(v)  # the common cells, formatted as the JSON encoder does, without its overhead
    if t is bool:
        return "true" if v else "false"
    if t is int:
        return int.__repr__(v)
    if _finite_float(v):
        return float.__repr__(v)
    if t is list and all(map(_finite_float, v)):
        return "[" + ",".join(map(float.__repr__, v)) + "]"
    return _encode_sorted(v) if isinstance(v, dict) else _encode(v)


def _short(v: Any, width: int = 60) -> str:
    t = v if isinstance(v, str) else json.dumps(v)
    return t if len(t) <= width else t[: width - 3] + "..."


def _lines(path: Path) -> Iterator[bytes]:
    """The complete lines of a file (each with its b"\\n"); a truncated last line is left out."""
    with open(path, "rb") as f:
        for line in f:
            if not line.endswith(b"\n"):
                return
            yield line


def iter_json_rows(path) -> tuple[dict, Iterator[dict]]:
    """Streams a result JSON file: returns its head ({"experiment", "kind", "marl_ik_cpp",
    "summary"}, whatever precedes "rows") and an iterator over its rows, one at a time
    (close it, or read it to the end, to close the file).

    Raises ValueError if the head is not that of a result file; the iterator stops at the
    end of the rows, or where the file is damaged or cut."""
    stream = _json_stream(path)
    return next(stream), stream


def _json_stream(path) -> Iterator[dict]:
    """Yields the head of a result JSON file (see iter_json_rows), then its rows."""
    decoder = json.JSONDecoder()
    with open(path, encoding="utf-8", errors="surrogateescape") as f:
        buf, pos, size, eof = "", 0, 1 << 20, False

        def fill() -> bool:
            nonlocal buf, pos, eof
            chunk = "" if eof else f.read(size)
            if not chunk:
                eof = True
                return False
            buf, pos = buf[pos:] + chunk, 0
            return True

        def take(text: str) -> bool:
            nonlocal pos
            while True:
                while pos < len(buf) and buf[pos] in " \t\r\n":
                    pos += 1
                if len(buf) - pos >= len(text) or not fill():
                    break
            if buf.startswith(text, pos):
                pos += len(text)
                return True
            return False

        def value():
            nonlocal pos, size
            take("")
            while True:
                try:
                    v, end = decoder.raw_decode(buf, pos)
                    if end < len(buf) or eof:  # a number at the end could go on in the next chunk
                        pos = end
                        return v
                except json.JSONDecodeError:
                    pass
                if not fill():
                    raise ValueError(f"{path}: damaged or cut JSON")
                size = min(2 * size, 1 << 28)  # a big value: read more at a time

        if not take("{"):
            raise ValueError(f"{path} is not a result file of marl_ik_cpp")
        head: dict = {}
        while True:
            key = value()
            if not isinstance(key, str) or not take(":"):
                raise ValueError(f"{path} is not a result file of marl_ik_cpp")
            if key == "rows":
                break
            head[key] = value()
            if not take(","):
                raise ValueError(f"{path} has no rows")
        if not take("["):
            raise ValueError(f"{path}: its rows are not a list")
        yield head
        if take("]"):
            return
        while True:
            try:
                row = value()
            except ValueError:
                return
            if not isinstance(row, dict):
                return
            yield row
            if not take(","):
                return


class _Cells:
    """Serialises rows for the CSV and the journal; the CSV text of the robot and config
    dicts that many rows share (the same objects, from one task block) is made once."""

    def __init__(self, columns: list[str]) -> None:
        self.columns = columns
        self._dicts: dict[int, tuple[Any, str]] = {}
        self._buf = io.StringIO()
        self._writer = csv.writer(self._buf)

    def cell(self, v: Any) -> str:
        if not isinstance(v, dict):
            return csv_value(v)
        hit = self._dicts.get(id(v))
        if hit is not None and hit[0] is v:
            return hit[1]
        if len(self._dicts) > 256:
            self._dicts.clear()
        text = csv_value(v)
        self._dicts[id(v)] = (v, text)
        return text

    def csv_line(self, row: Mapping) -> str:
        self._buf.seek(0)
        self._buf.truncate()
        self._writer.writerow([self.cell(row.get(c, "")) for c in self.columns])
        return self._buf.getvalue()

    @staticmethod
    def json_line(row: Mapping) -> str:
        """json.dumps(row, separators=(",", ":")) + "\\n"."""
        return _encode(row) + "\n"


class ResultFile:
    """The CSV, journal and JSON of one experiment in an (entered) :class:`OutputDir`.

    Opened fresh, it replaces the experiment's old files (logging that it does). Opened
    with resume=True, it keeps the rows that an earlier run left and both files confirm,
    after checking them against the tasks (and cut back to the start of a sequence the
    earlier run left unfinished); each kept row (with its history) goes to on_row(row), in
    order, and `done` is their number. append() then adds the next row, finish(summary)
    writes the JSON. The rows' columns and result fields are those of the tasks' schema
    (:class:`~marl_ik_cpp.rows.RowSchema`)."""

    def __init__(self, out: OutputDir, name: str, kind: str, tasks: TaskList, history: bool, resume: bool,
                 on_row: Callable[[dict], None]):
        self.out = out
        self.name, self.kind = name, kind
        self.csv_path = out.path / f"{name}.csv"
        self.json_path = out.path / f"{name}.json"
        self.journal_path = out.path / f"{name}{JOURNAL_SUFFIX}"
        self._names = [self.csv_path.name, self.json_path.name, self.journal_path.name]
        self.tasks = tasks
        self.history = history
        self.schema = tasks.schema
        self.fields = tuple(self.schema.fields)
        self.columns = self.schema.columns(tasks.sample_rows(dict.fromkeys(self.fields)))
        self._ident = [c for c in self.columns if c not in self.fields]
        self._cells = _Cells(self.columns)
        digest = hashlib.sha256(json.dumps([kind, self.columns]).encode())
        for b in tasks.blocks:
            b.digest(digest)
        robots = tasks.robot_fingerprints()
        digest.update(json.dumps(robots).encode())
        self.header = {"experiment": name, "kind": kind, "marl_ik_cpp": __version__, "tasks": len(tasks),
                       "fingerprint": digest.hexdigest(), "robots": robots}
        existing = out.check(self._names)
        self.done = 0
        if resume:
            self.done = self._resume(on_row)
        else:
            say_replaced(out.path, existing)
            self._start_fresh()
        self._journal = open(self.journal_path, "a")
        self._csv = open(self.csv_path, "a", newline="")
        self._synced = time.monotonic()

    # -- writing

    def _start_fresh(self) -> None:
        self.out.claim(self._names)
        self.out.set_experiment(self.name, None)
        self.json_path.unlink(missing_ok=True)  # a JSON file means: the experiment is complete
        # the journal first: a CSV row always has its journal line
        replace_atomically(self.journal_path, lambda f: f.write(json.dumps(self.header, separators=_SEP) + "\n"))
        replace_atomically(self.csv_path, lambda f: csv.writer(f).writerow(self.columns))

    def append(self, row: Mapping) -> None:
        """Writes the next row (the one of task `done`) and flushes it."""
        self._journal.write(self._cells.json_line(row))
        self._journal.flush()
        self._csv.write(self._cells.csv_line(row))
        self._csv.flush()
        self.done += 1
        if time.monotonic() - self._synced >= FSYNC_SECONDS:
            self.sync()

    def sync(self) -> None:
        for f in (self._journal, self._csv):
            if not f.closed:
                f.flush()
                os.fsync(f.fileno())
        self._synced = time.monotonic()

    def close(self) -> None:
        try:
            self.sync()
        finally:
            self._journal.close()
            self._csv.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def finish(self, summary: Mapping) -> dict[str, str]:
        """Writes <name>.json (the summary, then the journal's rows; atomically), records the
        experiment as complete in the manifest and removes the journal."""
        if self.done != len(self.tasks):
            raise RuntimeError(f"{self.name}: finish() after {self.done} of {len(self.tasks)} rows")  # a bug
        self.close()
        head = json.dumps({"experiment": self.name, "kind": self.kind, "marl_ik_cpp": __version__,
                           "summary": summary}, separators=_SEP)

        def write(f) -> None:
            f.write(head[:-1] + ',"rows":[')
            lines = _lines(self.journal_path)
            next(lines)  # the header
            for k, line in enumerate(lines):
                f.write(("," if k else "") + line[:-1].decode("utf-8", "surrogateescape"))
            f.write("]}")

        replace_atomically(self.json_path, write)
        self.out.set_experiment(self.name, {k: v for k, v in self.header.items() if k != "experiment"})
        self.journal_path.unlink(missing_ok=True)
        return {"csv": str(self.csv_path), "json": str(self.json_path)}

    # -- resuming

    def _refuse(self, what: str) -> ResumeMismatch:
        return ResumeMismatch(f"cannot resume: {self.csv_path} holds the results of a different experiment: "
                              f"{what}. Run without resume to start over, or write to another directory")

    def _identity(self, k: int) -> list[str]:
        row = self.schema.row(self.tasks[k], {})
        return [self._cells.cell(row.get(c, "")) for c in self._ident]

    def _check_identity(self, k: int, cells: dict) -> None:
        expected = self._identity(k)
        for c, exp in zip(self._ident, expected):
            if cells[c] == exp:
                continue
            task = self.tasks[k]
            labels = ", ".join(f"{key} {v}" for key, v in task.labels.items() if key != "experiment")
            where = f"row {k + 1}" + (f" ({labels})" if labels else "")
            got, want = parse_value(cells[c]), parse_value(exp)
            if isinstance(got, dict) and isinstance(want, dict):
                keys = sorted(set(got) | set(want), key=str)
                diffs = [f"{key}: {_short(got.get(key, '(none)'), 30)} in the file, "
                         f"{_short(want.get(key, '(none)'), 30)} now" for key in keys
                         if got.get(key, None) != want.get(key, None)]
                raise self._refuse(f"{where} has another {c} ({'; '.join(diffs[:4])})")
            raise self._refuse(f"{where} has {c} {_short(cells[c])}, this experiment {_short(exp)}")

    def _check_header(self, found: Mapping, source: str) -> None:
        """The journal's header (or a complete JSON's) against this experiment's."""
        if found.get("kind") != self.kind:
            raise self._refuse(f"{source} is of a {found.get('kind')} experiment, this is a {self.kind}")
        if found.get("marl_ik_cpp") != __version__:
            raise self._refuse(f"{source} was written by marl_ik_cpp {found.get('marl_ik_cpp')}, this is "
                               f"{__version__} (its results may differ)")
        if "tasks" in found and found["tasks"] != len(self.tasks):
            raise self._refuse(f"{source} is of a run of {found.get('tasks')} solves, this experiment has "
                               f"{len(self.tasks)}")
        if "robots" in found and found["robots"] != self.header["robots"]:
            raise self._refuse(f"the robot differs from the one of the rows written, although its spec is the same "
                               f"(content fingerprint {', '.join(map(str, found['robots']))} in {source}, "
                               f"{', '.join(self.header['robots'])} now: was its URDF file changed?)")
        if "fingerprint" in found and found["fingerprint"] != self.header["fingerprint"]:
            raise self._refuse(f"the rows written match, but the solves still to do differ ({source} has "
                               "another fingerprint of the targets, seeds and configs)")

    def _csv_rows(self) -> Iterator[tuple[dict, bytes]]:
        """The CSV's rows that are those of this experiment's tasks, in order, each with its
        line: raises ResumeMismatch at a row of another experiment, stops at a damaged one."""
        lines = _lines(self.csv_path)
        head = next(lines, None)
        if head is None:
            return
        header = next(csv.reader([head.decode("utf-8", "surrogateescape")]))
        for k, line in enumerate(lines):
            if k == 0 and header != self.columns:
                raise self._refuse(f"its columns are {','.join(header)}, this experiment writes "
                                   f"{','.join(self.columns)}")
            rec = next(csv.reader([line.decode("utf-8", "surrogateescape")]), [])
            if len(rec) != len(self.columns):
                return  # a damaged line: it and everything after are redone
            if k >= len(self.tasks):
                raise self._refuse(f"it holds more rows than the {len(self.tasks)} of this experiment")
            cells = dict(zip(self.columns, rec))
            self._check_identity(k, cells)
            fields = {c: _field_value(c, cells[c]) for c in self.fields}
            row = self.schema.row(self.tasks[k], fields)
            if self._cells.csv_line(row).encode("utf-8", "surrogateescape") != line:
                return  # would not be written back the same
            yield row, line

    def _confirmed(self, rows: Iterator[dict]) -> Iterator[dict]:
        """The full rows (history too) of a journal or JSON, one per valid CSV row, while they agree."""
        for (row, _), full in zip(self._csv_rows(), rows):
            if not isinstance(full, dict) or (self.history and not isinstance(full.get("history"), dict)):
                return
            if {k: v for k, v in full.items() if k != "history"} != row:
                return
            yield full

    def _journal_rows(self) -> tuple[dict | None, Iterator[dict]]:
        lines = _lines(self.journal_path)
        try:
            head = json.loads(next(lines))
        except (StopIteration, ValueError):
            head = None

        def rows() -> Iterator[dict]:
            for line in lines:
                try:
                    yield json.loads(line)
                except ValueError:
                    return
        return (head if isinstance(head, dict) else None), rows()

    def _resume(self, on_row: Callable[[dict], None]) -> int:
        """Checks the earlier run's files (refusing another experiment's before writing
        anything), then rewrites them to hold the rows they confirm. Returns their number."""
        if not self.csv_path.is_file() or sum(1 for _ in zip(range(2), _lines(self.csv_path))) < 2:
            self._start_fresh()  # no row yet (at most the header)
            return 0
        n_csv = sum(1 for _ in self._csv_rows())  # checks every row's labels, seed, target, robot, config
        source = self._check_source()
        if source is None or n_csv == 0:
            self._start_fresh()
            return 0
        self.out.claim(self._names)
        rows = self._journal_rows()[1] if source == "journal" else iter_json_rows(self.json_path)[1]
        csv_tmp, csv_fd = temporary_path(self.csv_path)
        journal_tmp, journal_fd = temporary_path(self.journal_path)
        done = 0
        try:
            with os.fdopen(csv_fd, "w", newline="") as c, os.fdopen(journal_fd, "w") as j:
                csv.writer(c).writerow(self.columns)
                j.write(json.dumps(self.header, separators=_SEP) + "\n")
                pending: list[dict] = []  # the rows of a sequence, kept only once it is complete
                for full in self._confirmed(rows):
                    pending.append(full)
                    if self.tasks.unit_start(done + len(pending)) < done + len(pending):
                        continue
                    for row in pending:
                        j.write(self._cells.json_line(row))
                        c.write(self._cells.csv_line(row))
                        on_row(row)
                    done += len(pending)
                    pending = []
                for f in (c, j):
                    f.flush()
                    os.fsync(f.fileno())
            if done < len(self.tasks):
                self.out.set_experiment(self.name, None)
                self.json_path.unlink(missing_ok=True)  # a JSON file means: the experiment is complete
            os.replace(journal_tmp, self.journal_path)  # the journal first: a CSV row always has its line
            os.replace(csv_tmp, self.csv_path)
        except BaseException:
            csv_tmp.unlink(missing_ok=True)
            journal_tmp.unlink(missing_ok=True)
            raise
        return done

    def _check_source(self) -> str | None:
        """Which file confirms the CSV's rows ("journal" or "json"; None: none, start over),
        after checking its header against this experiment's."""
        if self.journal_path.is_file():
            head, _ = self._journal_rows()
            if head is not None:
                self._check_header(head, self.journal_path.name)
                return "journal"
            if not self.json_path.is_file():
                return None  # an unreadable journal and no JSON: nothing is confirmed
        if self.json_path.is_file():
            try:
                head, rows = iter_json_rows(self.json_path)
                rows.close()
            except ValueError:
                head = None
            if head is not None:
                found = {**head, **(self.out.experiment(self.name) or {})}
                if "tasks" not in found:  # not in the manifest (an older directory): count the rows
                    found["tasks"] = sum(1 for _ in iter_json_rows(self.json_path)[1])
                self._check_header(found, self.json_path.name)
                return "json"
        raise self._refuse(f"it has rows, but neither {self.journal_path.name} nor {self.json_path.name} "
                           "is beside it to check them against")
