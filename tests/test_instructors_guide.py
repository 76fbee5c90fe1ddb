"""docs/instructors.md, followed literally: its blocks install labkit and JupyterLab, build a new
lab, check it, grade three submissions, take hand-graded points and export them. The only steps
done by code here are the ones a person does: handing in (three students' notebooks) and filling
in the points. What the guide says of the tools' output (validate's cell numbers, the manual page's
file names, the export's columns, the feedback's headings) is checked against that output."""

import csv
import html
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("nbclient")
packaging_req = pytest.importorskip("packaging.requirements")

try:
    import tomllib
except ModuleNotFoundError:      # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
GUIDE = ROOT / "docs" / "instructors.md"
BLOCK = re.compile(r"```(python|sh)\n# guide: ([\w-]+)\n(.*?)```", re.S)


def blocks():
    return {name: (lang, code) for lang, name, code in BLOCK.findall(GUIDE.read_text())}


def _run(course, name, env):
    lang, code = blocks()[name]
    cmd = [sys.executable, "-c", code] if lang == "python" else ["bash", "-euo", "pipefail", "-c", code]
    r = subprocess.run(cmd, cwd=course, env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"guide step {name!r} failed:\n{r.stdout}\n{r.stderr}"
    return r


def _section(number):
    """The text of the guide's section ``## <number>. ...``, up to the next section."""
    text = GUIDE.read_text(encoding="utf-8")
    return re.search(rf"(?ms)^## {number}\. .*?(?=^## )", text).group(0)


def _labkit(*args, cwd, env):
    return subprocess.run([str(Path(sys.executable).parent / "labkit"), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def test_the_guide_names_its_steps():
    assert list(blocks()) == ["install", "make-lab", "validate-assign", "check", "grade", "manual", "merge", "export",
                              "autotest-lab", "autotest-assign", "autotest-grade"]


def test_following_the_guide_grades_a_new_lab(tmp_path):
    import nbformat
    course = tmp_path / "course"
    (course / "solutions").mkdir(parents=True)
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    _run(course, "make-lab", env)
    _run(course, "validate-assign", env)
    out = _run(course, "check", env).stdout
    assert "q1-tests" in out and "0 of 2" in out and "NotImplementedError" in out
    # three students hand in
    ex = nbformat.read(str(course / "exercises" / "lab90_hello.ipynb"), as_version=4)
    assert "YOUR ANSWER HERE" in ex.cells[-1].source and "Why does" in ex.cells[-2].source
    answers = {"ana": ("def double(x):\n    return 2 * np.asarray(x)", "Broadcasting: 2 * x acts elementwise."),
               "ben": ("def double(x):\n    return x + x if np.isscalar(x) else x", "It just does."),
               "cho": (None, None)}
    for student, (code, why) in answers.items():
        nb = nbformat.from_dict(json.loads(json.dumps(ex)))
        for cell in nb.cells:
            gid = cell.metadata.get("nbgrader", {}).get("grade_id")
            if gid == "q1-double" and code:
                cell.source = code
            if gid == "q2-why" and why:
                cell.source = why
        (course / "submissions" / student).mkdir(parents=True)
        nbformat.write(nb, str(course / "submissions" / student / "lab90_hello.ipynb"))
    _run(course, "grade", env)
    table = json.loads((course / "grades" / "lab90.json").read_text())["submissions"]
    assert {s: r["questions"]["q1-tests"]["score"] for s, r in table.items()} == {"ana": 2, "ben": 0, "cho": 0}
    assert table["ana"]["needs_manual"] == ["q2-why"] and table["cho"]["needs_manual"] == []
    assert sorted(os.listdir(course / "feedback")) == ["ana.html", "ben.html", "cho.html"]
    # each row is titled by the lab's own heading, its points said once (the heading states them)
    sol = nbformat.read(str(course / "solutions" / "lab90_hello.ipynb"), as_version=4)
    headings = {c.id: c.source.split("\n")[0].lstrip("# ").strip() for c in sol.cells if c.id in ("q1-text", "q2-text")}
    page = (course / "feedback" / "ana.html").read_text(encoding="utf-8")
    for heading in headings.values():
        assert page.count(f"<b>{html.escape(heading)}</b>") == 1, (heading, page)
    assert "· 2 points" not in page, page
    # the instructor fills in the hand-graded points
    _run(course, "manual", env)
    # the page's download and the merge command it shows are the guide's file names
    merge_command = blocks()["merge"][1].strip().splitlines()[-1]
    page = (course / "manual.html").read_text(encoding="utf-8")
    shown = html.unescape(re.search(r"<code>(labkit grade manual-merge [^<]*)</code>", page).group(1))
    assert merge_command.startswith(shown + " "), (shown, merge_command)
    assert 'data-csv="manual.csv"' in page and 'data-table="grades/lab90.json"' in page
    with open(course / "manual.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert {r["student"] for r in rows} >= {"ana", "ben"}
    assert any("Broadcasting" in r["answer"] for r in rows)
    for r in rows:
        if r["student"]:  # each question's first row holds the model answer, for reference
            r["points"] = {"ana": "2", "ben": "0.5"}.get(r["student"], "0")
    with open(course / "manual.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    _run(course, "merge", env)
    table = json.loads((course / "grades" / "lab90.json").read_text())["submissions"]
    assert {s: r["score"] for s, r in table.items()} == {"ana": 4, "ben": 0.5, "cho": 0}
    assert all(not r["needs_manual"] for r in table.values())
    assert "Broadcasting" in (course / "feedback" / "ana.html").read_text()
    _run(course, "export", env)
    for name in ("canvas.csv", "moodle.csv"):
        text = (course / name).read_text()
        assert "ana" in text and "4" in text, text
    # labkit grade export --help lists every column the files have (all but the lab's own, named after it)
    helped = _labkit("grade", "export", "--help", cwd=course, env=env)
    assert helped.returncode == 0, helped.stderr
    said = " ".join(helped.stdout.split())
    for name in ("canvas.csv", "moodle.csv"):
        with open(course / name, newline="") as f:
            rows = list(csv.reader(f))
        assert rows[0][-1] == "lab90_hello", rows[0]
        for column in rows[0][:-1] + (["Points Possible"] if name == "canvas.csv" else []):
            assert column in said, (name, column, said)
        assert all(column in " ".join(_section(5).split()) for column in rows[0][:-1])   # and so does the guide


def test_the_guides_autotest_lab_assigns_and_grades(tmp_path):
    """Section 8: a lab written with ### AUTOTEST: hashes in the exercise, 2 points honest, 0 wrong."""
    import nbformat
    course = tmp_path / "course"
    (course / "solutions").mkdir(parents=True)
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    _run(course, "autotest-lab", env)
    assert _run(course, "autotest-assign", env).stdout.split()[-1] == "8"
    ex = nbformat.read(str(course / "exercises" / "lab91_squares.ipynb"), as_version=4)
    tests = ex.cells[2].source
    assert "AUTOTEST" not in tests and "squares(10)" not in tests  # the hidden ones left with their region
    assert "[1, 4, 9, 16]" not in tests and "1, 4, 9, 16" not in tests  # no expected value in clear
    for student, body in (("ana", "return [i * i for i in range(1, n + 1)]"),
                          ("ben", "return [2 * i for i in range(1, n + 1)]")):
        nb = nbformat.from_dict(json.loads(json.dumps(ex)))
        nb.cells[1].source = f"def squares(n):\n    {body}"
        (course / "submissions").mkdir(exist_ok=True)
        nbformat.write(nb, str(course / "submissions" / f"{student}.ipynb"))
    _run(course, "autotest-grade", env)
    table = json.loads((course / "grades" / "lab91.json").read_text())["submissions"]
    assert {s: r["score"] for s, r in table.items()} == {"ana": 2, "ben": 0}
    assert "squares(1) are not correct" in table["ben"]["questions"]["squares-tests"]["message"]



def test_validate_numbers_cells_as_the_guide_says(tmp_path):
    """Section 2's example message is what labkit validate prints for the guide's lab without its points."""
    import nbformat
    course = tmp_path / "course"
    (course / "solutions").mkdir(parents=True)
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    _run(course, "make-lab", env)
    path = course / "solutions" / "lab90_hello.ipynb"
    nb = nbformat.read(str(path), as_version=4)
    index = next(i for i, c in enumerate(nb.cells) if c.metadata.get("nbgrader", {}).get("grade_id") == "q1-tests")
    del nb.cells[index].metadata["nbgrader"]["points"]
    nbformat.write(nb, str(path))
    r = _labkit("validate", "solutions/", cwd=course, env=env)
    assert r.returncode == 1
    example = re.search(r"`(solutions/lab90_hello\.ipynb: cell \d+ \(q1-tests\): [^`]*)`", _section(2)).group(1)
    assert example in r.stderr.splitlines(), (example, r.stderr)
    assert f": cell {index + 1} (q1-tests)" in example          # the first cell is cell 1


def test_the_guide_tells_to_click_the_property_inspectors_check_mark():
    """Without the click JupyterLab drops the pasted metadata: step 1 must say so where it sends you there."""
    text = " ".join(_section(1).split())
    inspector = text.index("Property Inspector")
    assert "✓" in text[inspector:inspector + 600] and "lost" in text[inspector:inspector + 600], text


def _extra_requirements(extras):
    """Every requirement name the ``extras`` of pyproject.toml bring, self-references followed."""
    optional = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    names, todo = set(), list(extras)
    while todo:
        for spec in optional[todo.pop()]:
            req = packaging_req.Requirement(spec)
            if req.name == "labkit-robotics":
                todo.extend(req.extras)
            else:
                names.add(req.name)
    return names


def test_the_guides_install_brings_jupyterlab_and_runs(built_wheel, tmp_path):
    """What you need: the wheel's grading and viz extras and JupyterLab, installed by the guide's command.

    Run as written in a new venv beside a copy of the repository (the wheel ``./run wheel`` built), pip
    reaching no index: the packages come from the project venv (a ``.pth`` line, as in
    tests/test_install_docs.py)."""
    from test_install_docs import WHEEL, _deps_pth, _wheel_cache
    (command,) = blocks()["install"][1].strip().splitlines()
    m = re.fullmatch(r'pip install "(\S+)\[([a-z,]+)\]"((?: [a-z0-9-]+)*)', command)
    assert m and m.group(1) == WHEEL, command
    extras, named = m.group(2).split(","), m.group(3).split()
    assert {"grading", "viz"} <= set(extras) and "jupyterlab" in named + sorted(_extra_requirements(extras))
    venv = tmp_path / "venv"
    subprocess.run([getattr(sys, "_base_executable", sys.executable), "-m", "venv", str(venv)], check=True,
                   timeout=300)
    site_dir = next((venv / "lib").glob("python3*/site-packages"))
    (site_dir / "_labkit_test_deps.pth").write_text(_deps_pth())
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PIP_", "PYTHON", "VIRTUAL_ENV"))}
    env.update(PATH=f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '/usr/bin:/bin')}", PIP_NO_INDEX="1",
               PIP_CONFIG_FILE=os.devnull, PIP_DISABLE_PIP_VERSION_CHECK="1",
               PIP_FIND_LINKS=str(_wheel_cache(tmp_path / "wheels")))
    r = subprocess.run(["bash", "-euo", "pipefail", "-c", command], cwd=built_wheel["repo"], env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    lab = subprocess.run([str(venv / "bin" / "python"), "-m", "jupyterlab", "--version"], env=env, capture_output=True,
                         text=True, timeout=120)
    assert lab.returncode == 0 and int(lab.stdout.strip().split(".")[0]) >= 4, lab.stdout + lab.stderr
    where = subprocess.run([str(venv / "bin" / "python"), "-c", "import labkit; print(labkit.__file__)"], env=env,
                           cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert where.stdout.strip().startswith(str(venv)), where.stdout + where.stderr
