"""Papers are cited by bibliography key ([DesktopArm] §4.2), never by file-hash name or "seed 00N".

Scans what a user reads: README.md, hardware/ (READMEs, configs, URDFs), docs/, labkit/**/*.py,
notebooks/, solutions/, exercises/, benchmarks/.
"""
import re
from pathlib import Path

import pytest

from labkit.bibliography import BIBLIOGRAPHY, cite

ROOT = Path(__file__).resolve().parents[1]
PATTERNS = ["README.md", "hardware/**/*", "docs/**/*", "labkit/**/*.py", "notebooks/*.ipynb",
            "solutions/*.ipynb", "exercises/*.ipynb", "benchmarks/*.py"]
TEXT = {".md", ".py", ".ipynb", ".toml", ".xml", ".urdf", ".txt", ".rst"}
SKIP = ()
HASH_NAME = re.compile(r"\d{3}_[0-9a-f]{16}\.txt")
SEED = re.compile(r"seed 00[0-2]", re.I)          # numpy seeds are written seed=N, never "seed 00N"
KEY = re.compile(r"\[([A-Z][A-Za-z]+)\](?!\()")   # [Key], not a markdown link [text](url)


def user_files():
    files = set()
    for pattern in PATTERNS:
        files.update(p for p in ROOT.glob(pattern) if p.is_file() and p.suffix in TEXT)
    rel = sorted(str(p.relative_to(ROOT)).replace("\\", "/") for p in files)
    return [r for r in rel if not r.startswith(SKIP) and "__pycache__" not in r]


FILES = user_files()


def read(rel):
    return (ROOT / rel).read_text(encoding="utf-8")


def test_files_found():
    assert "README.md" in FILES and any(f.startswith("solutions/") for f in FILES)
    assert "labkit/bibliography.py" in FILES


@pytest.mark.parametrize("rel", FILES)
def test_no_hash_names_or_seed_numbers(rel):
    bad = [m.group(0) for rx in (HASH_NAME, SEED) for m in rx.finditer(read(rel))]
    assert not bad, f"{rel} cites a paper as {sorted(set(bad))}: use its key, e.g. [DesktopArm] §4.2"


def test_every_cited_key_is_in_the_bibliography():
    unknown = {(rel, k) for rel in FILES for k in KEY.findall(read(rel))
               if k.endswith(("Arm", "Handover", "Scara")) and k not in BIBLIOGRAPHY}
    assert not unknown
    cited = {k for rel in FILES for k in KEY.findall(read(rel)) if k in BIBLIOGRAPHY}
    assert cited == set(BIBLIOGRAPHY), f"never cited: {set(BIBLIOGRAPHY) - cited}"


def test_bibliography_entries_and_cite():
    for key, entry in BIBLIOGRAPHY.items():
        assert set(entry) == {"title", "authors", "venue", "year"} and entry["title"]
        assert cite(key).startswith(entry["title"]) and cite(f"[{key}]") == cite(key)
    assert cite("PandaHandover") == ("Vision-based robotic pick-and-handover maneuvers using variable "
                                     "impedance control (QiGuang Chen, thesis, Dalhousie University 2023)")
    with pytest.raises(KeyError):
        cite("Nope")


def test_readme_lists_every_paper_by_title_and_key():
    readme = read("README.md")
    refs = " ".join(readme[readme.index("## References"):].split())
    for key, entry in BIBLIOGRAPHY.items():
        assert f"[{key}]" in refs and entry["title"][1:] in refs


def test_notebooks_give_each_papers_title_at_first_citation():
    for rel in (f for f in FILES if f.endswith(".ipynb")):
        text = read(rel)
        for key, entry in BIBLIOGRAPHY.items():
            first = text.find(f"[{key}]")
            if first >= 0:
                assert entry["title"][1:] in text[:first], f"{rel}: first [{key}] lacks the title"
