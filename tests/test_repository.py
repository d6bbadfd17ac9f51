"""The repository keeps its own references straight: code comments cite sections of
docs/design.md that exist (no external DESIGN.md), every file of the code and its tests
cited by path (cpp/..., python/..., tests/...) is there (the module folders, README
"Layout"), benchmarks/out holds only results (JSON and their plots, matching .gitignore)
and every result file the docs cite is there."""

import pathlib
import re
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def tracked():
    try:
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [ROOT / p for p in out.split()]


def texts():
    for p in tracked():
        if p.suffix in (".py", ".hpp", ".cpp", ".md", ".toml", ".txt") and p.is_file():
            yield p, p.read_text(encoding="utf-8", errors="replace")


def test_design_citations_name_existing_sections():
    design = (ROOT / "docs" / "design.md").read_text(encoding="utf-8")
    sections = set(re.findall(r"^## (\d+(?:\.\d+)?)\.? ", design, flags=re.M))
    bad = []
    for p, text in texts():
        if p.name == "test_repository.py":
            continue  # names the old file in its own messages
        if re.search(r"(?<![/\w])DESIGN\.md", text):
            bad.append(f"{p.relative_to(ROOT)}: cites DESIGN.md (not in the repository)")
        for sec in re.findall(r"docs/design\.md §(\d+(?:\.\d+)?)", text):
            if sec not in sections:
                bad.append(f"{p.relative_to(ROOT)}: docs/design.md §{sec} does not exist")
    assert not bad, "\n".join(bad)


def test_cited_code_and_test_files_exist():
    cited = re.compile(r"(?<![\w/.<-])((?:cpp|python|tests)/[\w./-]*\.\w+)")
    missing = []
    for p, text in texts():
        for path in cited.findall(text):
            path = path.rstrip(".")
            if not (ROOT / path).exists():
                missing.append(f"{p.relative_to(ROOT)}: {path}")
    assert not missing, "\n".join(missing)


def test_benchmark_out_holds_results_and_cited_ones_exist():
    files = [p for p in tracked() if p.is_relative_to(ROOT / "benchmarks" / "out")]
    assert files and all(p.suffix in (".json", ".png") for p in files), \
        [str(p) for p in files if p.suffix not in (".json", ".png")]
    missing = []
    for doc in [ROOT / "README.md", ROOT / "benchmarks" / "RESULTS.md",
                *sorted((ROOT / "docs").glob("*.md"))]:
        for name in re.findall(r"benchmarks/out/([\w./-]+\.\w+)\b", doc.read_text(encoding="utf-8")):
            if not (ROOT / "benchmarks" / "out" / name).exists():
                missing.append(f"{doc.name}: benchmarks/out/{name}")
    assert not missing, missing
