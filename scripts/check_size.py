#!/usr/bin/env python3
"""Checks the size limits of the hand-written sources: no file over 500 lines in
cpp/src, cpp/apps or python/marl_ik_cpp, no function over 80 lines.

- Python functions are measured with ``ast`` (from the ``def`` line to the last
  line of the body, decorators excluded).
- C++ functions are found by a brace scan that skips comments, strings and
  character literals: a ``{`` at namespace or class level whose header (the text
  since the last ``;``, ``}`` or ``{``) ends in ``)`` plus qualifiers (``const``,
  ``noexcept``, ``override``, a trailing return type, a constructor's initialiser
  list) opens a function body; lambdas inside a body count towards the body.
- Exempt: generated files (``_core.pyi``) and the binding registration functions
  of python/src (they are lists of ``def(...)`` calls), which are not scanned.

    python scripts/check_size.py            # exit 1 and list every file or function over a limit
    python scripts/check_size.py --top 10   # also print the largest files and functions
"""

from __future__ import annotations

import argparse
import ast
import re
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FILE_LIMIT = 500
FUNCTION_LIMIT = 80
SCANNED = ("cpp/src", "cpp/apps", "python/marl_ik_cpp")
GENERATED = {"python/marl_ik_cpp/_core.pyi"}


@dataclass
class Function:
    path: str
    name: str
    first: int  # 1-based line of the header
    lines: int


def python_functions(path: Path, rel: str) -> list[Function]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=rel)
    out = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            out.append(Function(rel, node.name, node.lineno, node.end_lineno - node.lineno + 1))
    return out


_QUALIFIED_END = re.compile(
    r"\)\s*(?:const|noexcept(?:\([^)]*\))?|override|final|mutable|&|&&|\s)*"
    r"(?:->\s*[\w:<>,\s*&]+)?\s*$"
)
_CONTROL = re.compile(r"^\s*(?:if|for|while|switch|catch|else|do|return|case)\b")


def _strip(text: str) -> str:
    """The text with comments, string and character literals blanked (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if m:
                end = text.find(")" + m.group(1) + '"', i)
                j = n if end < 0 else end + len(m.group(1)) + 2
                out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
                i = j
            else:
                out.append(c)
                i += 1
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def _header_name(header: str) -> str | None:
    """The function name if `header` (text before a '{') is a function's, else None."""
    h = header.strip()
    if not h or _CONTROL.match(h) or h.startswith("#"):
        return None
    # A constructor's initialiser list: cut at the ':' that follows the parameter list.
    m = re.match(r"(.*?\))\s*(?:noexcept\s*)?:\s*[\w:]+\s*[({]", h, re.S)
    if m:
        h = m.group(1)
    if not _QUALIFIED_END.search(h):
        return None
    # The name is the identifier (with ::, ~, operator) before the parameter list's '('.
    depth, k = 0, len(h) - 1
    while k >= 0:
        if h[k] == ")":
            depth += 1
        elif h[k] == "(":
            depth -= 1
            if depth == 0:
                break
        k -= 1
    before = h[:k].rstrip()
    m = re.search(r"((?:[\w~]+::)*(?:operator\s*\S+|~?\w+))\s*(?:<[^<>]*>)?$", before)
    if not m:
        return None
    name = m.group(1)
    if name in {"if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "alignof"}:
        return None
    if "=" in before.replace("==", "").replace("operator=", ""):  # `auto f = [...](...) {` and the like
        return None
    return name


def cpp_functions(path: Path, rel: str) -> list[Function]:
    text = _strip(path.read_text(encoding="utf-8"))
    out = []
    stack = []  # per open brace: (kind, name, first_line)
    header_start = 0
    line = 1
    for i, c in enumerate(text):
        if c == "\n":
            line += 1
        elif c in ";":
            if not any(kind == "function" for kind, _, _ in stack):
                header_start = i + 1
        elif c == "{":
            in_function = any(kind == "function" for kind, _, _ in stack)
            if in_function:
                stack.append(("block", None, line))
            else:
                header = text[header_start:i]
                name = _header_name(header.split("\n#")[-1] if "\n#" in header else header)
                if name:
                    # the header's first non-blank line
                    offset = len(header) - len(header.lstrip())
                    first = line - text[header_start + offset:i].count("\n")
                    stack.append(("function", name, first))
                else:
                    stack.append(("scope", None, line))
            header_start = i + 1
        elif c == "}":
            if stack:
                kind, name, first = stack.pop()
                if kind == "function":
                    out.append(Function(rel, name, first, line - first + 1))
            if not any(kind == "function" for kind, _, _ in stack):
                header_start = i + 1
    return out


def scan(root: Path) -> tuple[list[tuple[str, int]], list[Function]]:
    files, functions = [], []
    for top in SCANNED:
        for path in sorted((root / top).rglob("*")):
            rel = path.relative_to(root).as_posix()
            if not path.is_file() or rel in GENERATED or path.suffix not in {".py", ".cpp", ".hpp", ".h"}:
                continue
            n = path.read_text(encoding="utf-8").count("\n")
            files.append((rel, n))
            functions += python_functions(path, rel) if path.suffix == ".py" else cpp_functions(path, rel)
    return files, functions


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--top", type=int, default=0, help="also print the N largest files and functions")
    ap.add_argument("--root", type=Path, default=ROOT, help="the checkout to scan (default: this one)")
    args = ap.parse_args(argv)
    files, functions = scan(args.root)
    bad = [f"{rel}: {n} lines (limit {FILE_LIMIT})" for rel, n in files if n > FILE_LIMIT]
    bad += [f"{f.path}:{f.first}: {f.name} has {f.lines} lines (limit {FUNCTION_LIMIT})"
            for f in functions if f.lines > FUNCTION_LIMIT]
    if args.top:
        print("largest files:")
        for rel, n in sorted(files, key=lambda x: -x[1])[: args.top]:
            print(f"  {n:5d}  {rel}")
        print("longest functions:")
        for f in sorted(functions, key=lambda f: -f.lines)[: args.top]:
            print(f"  {f.lines:5d}  {f.path}:{f.first} {f.name}")
    for line in bad:
        print(line, file=sys.stderr)
    if bad:
        print(f"check_size: {len(bad)} over the limits", file=sys.stderr)
        return 1
    print(f"check_size: {len(files)} files, {len(functions)} functions within {FILE_LIMIT} / {FUNCTION_LIMIT} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main())
