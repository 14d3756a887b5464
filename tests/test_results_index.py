"""``results/`` holds the evidence for the current figures, and ``results/README.md`` says where each part came from.

- Every path under ``results/`` that ``README.md`` or a page of ``docs/`` cites exists (a glob such as
  ``results/execution/closed_loop*.jsonl`` matches at least one file). ``CHANGELOG.md`` is not read for this: it
  tells the history of runs that have left ``results/``.
- The index (the table of ``results/README.md``) has a row for every entry of ``results/``, and every row names an
  existing entry; a folder whose contents the index lists row by row (``execution/``) lists all of them.
- Each row says which command, commit (one that git knows) and machine made it, and which pages cite it; the
  pages it names cite it, the pages that cite it are named, and an entry no page cites has no place here.
- The *Removed* table names each superseded path and the commit where git still has it.
- ``results/`` totals under 10 MB.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest
from conftest import ROOT

RESULTS = ROOT / "results"
INDEX = RESULTS / "README.md"
LIMIT = 10_000_000
"""Bytes: the sum of the file sizes under ``results/``."""
COLUMNS = ("entry", "what it is", "command", "commit", "machine", "cited by")
REMOVED = ("removed", "what it was", "superseded by", "found at")
PLACEHOLDERS = {"", "-", "–", "—", "?", "todo", "tbd", "unknown", "n/a"}
NOT_CITATIONS = {
    "experiment_cluster": "docs/guides/dask.md: where its example of a run on a Dask cluster writes",
    "report_cluster": "docs/guides/dask.md: where that example's report goes",
}
"""Paths under ``results/`` that a page names without citing them (where a guide's example command writes), each
with the reason: they need not exist, and must not (an existing one is evidence, with a row in the index)."""

GLOB = re.compile(r"[*?\[]")
CITATION = re.compile(r"(?<![\w/.:-])(?:\.\./)*results/((?:[\w.*?-]+/?)+)")
"""A path under ``results/`` (also as ``../results/``); not ``COMMIT:results/PATH``, which names a file in history."""
PAGE = re.compile(r"(?<![\w/.-])((?:docs/[\w/.-]+|README|CHANGELOG)\.md)")
HEX = re.compile(r"\b[0-9a-f]{7,40}\b")
CODE = re.compile(r"`([^`]+)`")


def _pages() -> list[Path]:
    """The pages whose citations count: the README and every page of the docs (not the changelog)."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def _citations(page: Path, keep_examples: bool = False) -> list[tuple[int, str]]:
    """(line, path relative to ``results/``) for every path under ``results/`` the page names (but NOT_CITATIONS)."""
    found = []
    for number, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1):
        for match in CITATION.finditer(line):
            path = match.group(1).rstrip("/.")
            if path and (keep_examples or path not in NOT_CITATIONS):
                found.append((number, path))
    return found


def _denoted(path: str) -> list[str]:
    """The existing paths (relative to ``results/``) a cited path or glob stands for."""
    if GLOB.search(path):
        return sorted(p.relative_to(RESULTS).as_posix() for p in RESULTS.glob(path))
    return [path] if (RESULTS / path).exists() else []


def _all_citations() -> dict[str, list[str]]:
    """Cited path -> where it is cited (``page:line``), over the README and the docs."""
    cited: dict[str, list[str]] = {}
    for page in _pages():
        for number, path in _citations(page):
            cited.setdefault(path, []).append(f"{page.relative_to(ROOT)}:{number}")
    return cited


def _cells(line: str) -> list[str]:
    """A Markdown table row's cells (``\\|`` is a literal bar)."""
    cells = re.split(r"(?<!\\)\|", line.strip().strip("|"))
    return [c.strip().replace("\\|", "|") for c in cells]


def _table(columns: tuple[str, ...]) -> list[dict[str, str]]:
    """The rows of results/README.md's one table with these columns: each a dict over them, plus ``line``."""
    assert INDEX.is_file(), "results/README.md (the index of results/) is missing"
    lines = INDEX.read_text(encoding="utf-8").splitlines()
    header = [i for i, line in enumerate(lines) if line.lstrip().startswith("|")
              and tuple(c.lower() for c in _cells(line)) == columns]
    assert len(header) == 1, (f"results/README.md needs exactly one table with the columns {' | '.join(columns)}; "
                              f"found {len(header)}")
    rows = []
    for i in range(header[0] + 2, len(lines)):
        if not lines[i].lstrip().startswith("|"):
            break
        cells = _cells(lines[i])
        assert len(cells) == len(columns), f"results/README.md:{i + 1}: {len(cells)} cells, not {len(columns)}"
        rows.append({**dict(zip(columns, cells)), "line": str(i + 1)})
    assert rows, f"results/README.md: the table {' | '.join(columns)} has no rows"
    return rows


def _rows() -> list[dict[str, str]]:
    """The index table's rows."""
    return _table(COLUMNS)


def _entries(row: dict[str, str]) -> list[str]:
    """The paths (relative to ``results/``) a row's first cell names in backticks."""
    return [p.strip().removeprefix("results/").rstrip("/") for p in CODE.findall(row["entry"])]


def _indexed() -> dict[str, str]:
    """Every path the index names -> its row's line."""
    return {path: row["line"] for row in _rows() for path in _entries(row)}


def _is_in(path: str, entry: str) -> bool:
    return path == entry or path.startswith(entry + "/")


def test_every_cited_results_path_exists():
    cited = _all_citations()
    assert cited, "no page cites anything under results/: the pattern that finds citations is broken"
    missing = [f"results/{path}  ({', '.join(where)})" for path, where in sorted(cited.items()) if not _denoted(path)]
    assert not missing, "cited but not in results/ (a glob matching nothing counts as missing):\n  " + "\n  ".join(missing)


def test_the_example_paths_are_named_and_not_results():
    named = {path for page in _pages() for _, path in _citations(page, keep_examples=True)}
    wrong = [f"results/{path}: no page names it any more (drop it from NOT_CITATIONS)"
             for path in sorted(set(NOT_CITATIONS) - named)]
    wrong += [f"results/{path}: exists, so it is evidence (index it, drop it from NOT_CITATIONS)"
              for path in sorted(NOT_CITATIONS) if (RESULTS / path).exists()]
    assert not wrong, "NOT_CITATIONS:\n  " + "\n  ".join(wrong)


def test_every_entry_of_results_has_an_index_row():
    indexed = _indexed()
    entries = sorted(p.name for p in RESULTS.iterdir() if p != INDEX)
    missing = [f"results/{name}{'/' if (RESULTS / name).is_dir() else ''}" for name in entries if name not in indexed]
    assert not missing, "not in results/README.md's index:\n  " + "\n  ".join(missing)


def test_every_index_row_names_an_existing_entry():
    wrong = []
    for row in _rows():
        paths = _entries(row)
        if not paths:
            wrong.append(f"results/README.md:{row['line']}: no entry in backticks in the first cell")
        wrong += [f"results/README.md:{row['line']}: results/{p} does not exist" for p in paths if not _denoted(p)]
    assert not wrong, "index rows without an entry:\n  " + "\n  ".join(wrong)


def test_a_folder_listed_row_by_row_is_listed_whole():
    """When rows list what is inside a folder (``execution/...``), every file and folder in it has a row (or is
    inside one that has)."""
    indexed = {p for path in _indexed() for p in _denoted(path)}
    missing = []
    for folder in sorted({str(Path(p).parent) for p in indexed if "/" in p}):
        for child in sorted((RESULTS / folder).iterdir()):
            name = child.relative_to(RESULTS).as_posix()
            if not any(_is_in(name, p) for p in indexed if p.startswith(folder + "/")):   # not the folder's own row
                missing.append(f"results/{name}{'/' if child.is_dir() else ''}")
    assert not missing, "the index lists these folders' contents but not these:\n  " + "\n  ".join(missing)


def test_every_index_row_names_its_command_commit_and_machine():
    wrong = []
    for row in _rows():
        where = f"results/README.md:{row['line']} ({row['entry']})"
        for column in ("what it is", "command", "commit", "machine"):
            if row[column].strip("*_ ").lower() in PLACEHOLDERS:
                wrong.append(f"{where}: no {column}")
        if row["command"] and not CODE.search(row["command"]):
            wrong.append(f"{where}: the command is not in backticks")
        if not HEX.search(row["commit"]):
            wrong.append(f"{where}: the commit cell names no commit (7 or more hex digits)")
    assert not wrong, "incomplete index rows:\n  " + "\n  ".join(wrong)


def _git_history() -> None:
    """Skip unless this is a git checkout with its whole history."""
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    if subprocess.run(["git", "rev-parse", "--is-shallow-repository"], cwd=ROOT, capture_output=True,
                      text=True, check=False).stdout.strip() == "true":
        pytest.skip("a shallow clone: the index's commits may be older than its history")


def _git_knows(objects: list[str], kind: str) -> list[bool]:
    """For each object name (``HASH^{commit}``, ``HASH:PATH``): does git have it, as an object of this kind?"""
    answer = subprocess.run(["git", "cat-file", "--batch-check"], cwd=ROOT, capture_output=True, text=True,
                            input="".join(f"{o}\n" for o in objects), check=True).stdout.splitlines()
    return [out.split()[1:2] == [kind] for out in answer]   # else "missing" or "ambiguous"


def test_every_commit_the_index_names_is_in_git():
    _git_history()
    named = {(h, row["line"]) for row in _rows() for h in HEX.findall(row["commit"])}
    hashes = sorted({h for h, _ in named})
    unknown = {h for h, known in zip(hashes, _git_knows([f"{h}^{{commit}}" for h in hashes], "commit")) if not known}
    wrong = sorted(f"results/README.md:{line}: {h}" for h, line in named if h in unknown)
    assert not wrong, "commits git does not know (or not unambiguously):\n  " + "\n  ".join(wrong)


def test_every_removed_path_is_at_the_commit_named_for_it():
    """*Removed* names superseded paths and the commit that still has them (CHANGELOG.md points there)."""
    _git_history()
    wanted, wrong = [], []
    for row in _table(REMOVED):
        where = f"results/README.md:{row['line']}"
        commits = HEX.findall(row["found at"])
        paths = [p.strip().removeprefix("results/").rstrip("/") for p in CODE.findall(row["removed"])]
        if len(commits) != 1 or not paths:
            wrong.append(f"{where}: needs one commit and the removed paths in backticks")
            continue
        wrong += [f"{where}: results/{p} is still in results/" for p in paths if (RESULTS / p).exists()]
        wanted += [(where, f"{commits[0]}:results/{p}") for p in paths]
    known = _git_knows([name for _, name in wanted], "blob") if wanted else []
    trees = _git_knows([name for _, name in wanted], "tree") if wanted else []
    wrong += [f"{where}: git has no {name}" for (where, name), blob, tree in zip(wanted, known, trees)
              if not (blob or tree)]
    assert not wrong, "the Removed table:\n  " + "\n  ".join(wrong)


def test_the_pages_an_index_row_names_cite_it_and_those_that_cite_it_are_named():
    cited = {}   # page -> the existing paths it cites
    for page in [*_pages(), ROOT / "CHANGELOG.md"]:
        if page.is_file():
            cited[page.relative_to(ROOT).as_posix()] = {p for _, path in _citations(page) for p in _denoted(path)}
    docs = {page.relative_to(ROOT).as_posix() for page in _pages()}
    listed = {str(Path(p).parent) for p in _indexed() if "/" in p}   # folders whose rows are their contents'
    wrong = []
    for row in _rows():
        where = f"results/README.md:{row['line']} ({row['entry']})"
        entries = [p for path in _entries(row) for p in _denoted(path)]
        whole = all(e in listed for e in entries)   # its contents' rows name the pages
        named = set(PAGE.findall(row["cited by"]))
        citing = {page for page, paths in cited.items() if any(_is_in(p, e) for p in paths for e in entries)}
        wrong += [f"{where}: names {page}, which does not exist" for page in sorted(named - set(cited))]
        wrong += [f"{where}: names {page}, which does not cite it" for page in sorted((named & set(cited)) - citing)]
        if not whole:
            wrong += [f"{where}: {page} cites it, but the row does not name it" for page in sorted((citing & docs) - named)]
        if not citing & docs:
            wrong.append(f"{where}: neither README.md nor any docs page cites it (superseded: git rm it, and give it "
                         "a row in the Removed table with the commit that has it)")
    assert not wrong, "the index's 'cited by' column:\n  " + "\n  ".join(wrong)


def test_results_is_under_10_mb():
    sizes = {}
    for path in RESULTS.rglob("*"):
        if path.is_file() and not path.is_symlink():
            top = path.relative_to(RESULTS).parts
            key = "/".join(top[:2]) if top[0] == "execution" and len(top) > 1 else top[0]
            sizes[key] = sizes.get(key, 0) + path.stat().st_size
    total = sum(sizes.values())
    largest = "\n  ".join(f"{size / 1e6:6.2f} MB  results/{name}" for name, size in
                          sorted(sizes.items(), key=lambda kv: -kv[1])[:10])
    assert total < LIMIT, f"results/ holds {total / 1e6:.2f} MB (limit {LIMIT / 1e6:.0f} MB); largest:\n  {largest}"
