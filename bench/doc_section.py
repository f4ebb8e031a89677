"""The one writer of a benchmark's section in a Markdown file (docs/benchmarks.md,
docs/pose.md): the text between its BEGIN and END markers is replaced, or the section is
appended when the file has no such markers yet."""

from __future__ import annotations

from pathlib import Path


def write_section(path: Path, section: str, begin: str, end: str) -> None:
    """Puts `section` (which starts with `begin` and ends with `end`) into the file at `path`."""
    text = path.read_text() if path.is_file() else ""
    if begin in text and end in text:
        text = text[: text.index(begin)] + section + text[text.index(end) + len(end):]
    else:
        text = text.rstrip("\n") + "\n\n" + section + "\n"
    path.write_text(text)
