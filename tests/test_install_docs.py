"""The install steps of README.md and hardware/README.md run as written.

Every shell command in the two READMEs' code blocks that installs or sets something up (pip, venv,
apt, ``./run``, a venv's activation, ``jupyter``) is either run here or named below with the reason
it cannot be, so a new install command cannot slip in untested:

- run as written, in order, in a copy of the repository (what a clone holds; ``built_wheel`` in
  conftest.py, whose ``./run wheel`` is the READMEs' own) with ``HOME`` a temporary folder, so
  ``~/labkit-venv`` is made and filled there. Two things differ from a fresh Debian, neither in the
  commands: pip reaches no index (``PIP_NO_INDEX``; the packages labkit needs come from the project
  venv, seen through a ``.pth`` line written right after each ``python3 -m venv``, and setuptools,
  which a new venv shadows with its own, from a local wheel cache), and ``python3`` is the
  interpreter the project venv was made from;
- not run here: the Pi's apt packages (the emulated Pi userland installs them), PyPI's and PyTorch's
  indexes (checked instead: the torch range is pyproject's, the CPU index is PyTorch's, and the
  constraint file refuses every CUDA build, on fake wheels), ``./run test`` (this suite), a server.

The students' one command (``pip install --no-compile --extra-index-url <CPU index> -c
constraints/no-cuda.txt "<wheel>[student]"``) is run as written too: with no index reachable pip
ignores the extra index, and the ``student`` extra is checked against pyproject (torch's range is
``ml``'s, its marker leaves torch out on Linux ARM only) and against every lab's imports.
"""

import json
import os
import re
import site
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

packaging_req = pytest.importorskip("packaging.requirements")
from packaging.version import Version  # noqa: E402

try:
    import tomllib
except ModuleNotFoundError:      # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
READMES = ("README.md", "hardware/README.md")
WHEEL = "dist/labkit_robotics-0.1.0-py3-none-any.whl"
CPU_INDEX = "https://download.pytorch.org/whl/cpu"

#: a command that installs or sets up: a code block with one is an install block, every line of which
#: this test must account for
INSTALLISH = re.compile(r"(^|\s|/)(pip|apt|apt-get)\s|-m venv|^\./run\b|^\.\s+\S*activate$|^jupyter\s")
#: the students' one command (README.md, "For students"): the CPU index beside PyPI, CUDA refused
STUDENT = (r"^pip install --no-compile --extra-index-url " + re.escape(CPU_INDEX)
           + r" -c constraints/no-cuda\.txt \"" + re.escape(WHEEL) + r"\[student\]\"$")
#: run here as written
RUN = [re.compile(p) for p in (
    r"^\./run wheel$",
    r"^python3 -m venv (--system-site-packages )?~/labkit-venv$",
    r"^(~/labkit-venv/bin/)?pip install (-c constraints/no-cuda\.txt )?\"" + re.escape(WHEEL)
    + r"\[[a-z,]+\]\"( jupyterlab)?$",
    STUDENT,
    r"^\. ~/labkit-venv/bin/activate$",
    r"^~/labkit-venv/bin/labkit doctor$",
    r"^labkit labs ~/labs$",
)]
#: not run here, and why
ELSEWHERE = {
    r"^sudo apt( update| install -y [a-z0-9 .-]+)$":
        "Raspberry Pi OS's apt packages (python3-picamera2 is the Pi's): the emulated Pi userland installs them",
    r"^(~/labkit-venv/bin/)?pip install --index-url " + re.escape(CPU_INDEX) + r" \"torch[^\"]*\"$":
        "PyTorch's CPU index is not reachable from the test machine: test_cpu_torch_command checks it",
    r"^\./run (demo|test)$": "./run test is this suite, ./run demo is tests/test_demo.py's",
    r"^jupyter lab ~/labs$": "a server that runs until stopped",
    r"^labkit check ~/labs/exercises/lab\d\d_\w+\.ipynb$":
        "exits 1 on an untouched exercise by design; test_student_path.py checks every exercise from this wheel",
}


def shell_blocks(text):
    """The command lines of each fenced ``sh``/``bash`` block of ``text``, in order, comments dropped."""
    blocks = []
    for block in re.findall(r"(?ms)^[ \t]*```(?:sh|bash|console)[ \t]*\n(.*?)^[ \t]*```", text):
        joined = re.sub(r"\s*\\\n\s*", " ", block)
        lines = [re.sub(r"\s+#.*$", "", ln.strip()) for ln in joined.splitlines() if not ln.strip().startswith("#")]
        blocks.append([ln for ln in lines if ln])
    return blocks


def shell_lines(text):
    return [ln for b in shell_blocks(text) for ln in b]


def install_commands(readme):
    """Every line of the install blocks of ``readme`` (blocks with at least one install command), in order."""
    return [c for b in shell_blocks((ROOT / readme).read_text(encoding="utf-8")) if any(INSTALLISH.search(c) for c in b)
            for c in b]


def kind(command):
    if any(p.match(command) for p in RUN):
        return "run"
    for p, why in ELSEWHERE.items():
        if re.match(p, command):
            return why
    return None


def test_shell_lines_reads_indented_blocks_and_drops_comments():
    text = "x\n   ```bash\n   a --b   # why\n   # only a comment\n   c \\\n     d\n   ```\n```python\nno\n```\n"
    assert shell_lines(text) == ["a --b", "c d"]


@pytest.mark.parametrize("readme", READMES)
def test_every_install_command_is_run_here_or_says_why_not(readme):
    commands = install_commands(readme)
    assert commands, f"{readme} has no install command"
    unknown = [c for c in commands if kind(c) is None]
    assert not unknown, (f"{readme}: install commands this test neither runs nor accounts for (add them to RUN "
                         f"or ELSEWHERE in {Path(__file__).name}):\n  " + "\n  ".join(unknown))


def test_the_readmes_name_the_wheel_run_wheel_builds(built_wheel):
    assert f"dist/{built_wheel['wheel'].name}" == WHEEL
    for readme in READMES:
        assert WHEEL in (ROOT / readme).read_text(encoding="utf-8"), readme


def _deps_pth():
    """The project venv's site-packages, as a .pth file's lines (plain paths: its hooks are not run)."""
    dirs = [p for p in site.getsitepackages() + [sysconfig.get_paths()["purelib"]] if os.path.isdir(p)]
    return "\n".join(dict.fromkeys(dirs)) + "\n"


def _wheel_cache(where, names=("setuptools",)):
    """A local wheel cache: the project venv's installed ``names`` packed back into wheels.

    A fresh venv seeds its own (older) setuptools, which hides the project venv's behind the .pth line;
    torch needs setuptools >= 77, so pip would go to the index for it. Everything else comes through
    the .pth line.
    """
    import base64
    import hashlib
    from importlib import metadata

    where.mkdir(exist_ok=True)
    for name in names:
        dist = metadata.distribution(name)
        base = Path(dist.locate_file(""))
        files = [f for f in dist.files if "__pycache__" not in f.parts and not str(f).endswith("RECORD")
                 and (base / f).is_file()]
        info = next(f for f in dist.files if str(f).endswith(".dist-info/METADATA")).parent
        whl = where / f"{name.replace('-', '_')}-{dist.version}-py3-none-any.whl"
        record = []
        with zipfile.ZipFile(whl, "w", zipfile.ZIP_DEFLATED) as z:
            for f in files:
                data = (base / f).read_bytes()
                z.writestr(str(f), data)
                digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
                record.append(f"{f},sha256={digest},{len(data)}")
            record.append(f"{info}/RECORD,,")
            z.writestr(f"{info}/RECORD", "\n".join(record) + "\n")
    return where


def _script(commands, home):
    """The README's commands as one bash script; after each venv, the .pth line that replaces the index."""
    lines = ["set -euxo pipefail"]
    pth = _deps_pth().replace("'", "")
    for c in commands:
        if kind(c) != "run":
            lines.append(f": not run here: {c!r}")
            continue
        lines.append(c)
        if " -m venv " in c:
            site_dir = f"{home}/labkit-venv/lib/python{sys.version_info.major}.{sys.version_info.minor}/site-packages"
            lines.append(f"printf '%s' '{pth}' > {site_dir}/_labkit_test_deps.pth")
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def ran(built_wheel, tmp_path_factory):
    """Each README's install commands, run in order in the copy of the repository: {readme: (result, home)}."""
    bindir = tmp_path_factory.mktemp("bin")
    base = getattr(sys, "_base_executable", None) or sys.executable
    (bindir / "python3").symlink_to(base)
    cache = _wheel_cache(tmp_path_factory.mktemp("wheels"))
    out = {}
    for readme in READMES:
        home = tmp_path_factory.mktemp("home")
        env = {k: v for k, v in os.environ.items()
               if not k.startswith(("LABKIT_", "PYTHON", "VIRTUAL_ENV", "PIP_", "JUPYTER"))}
        env.update(HOME=str(home), PATH=f"{bindir}{os.pathsep}{env.get('PATH', '/usr/bin:/bin')}",
                   PIP_NO_INDEX="1", PIP_CONFIG_FILE=os.devnull, PIP_DISABLE_PIP_VERSION_CHECK="1",
                   PIP_FIND_LINKS=str(cache))
        commands = [c for c in install_commands(readme) if c != "./run wheel"]   # built_wheel ran that one
        script = _script(commands, home)
        r = subprocess.run(["bash", "-c", script], cwd=built_wheel["repo"], env=env, capture_output=True,
                           text=True, timeout=900)
        out[readme] = (r, home, env)
    return out


@pytest.mark.parametrize("readme", READMES)
def test_install_commands_run_as_written(ran, readme):
    r, home, env = ran[readme]
    assert r.returncode == 0, f"{readme}: a command failed:\n{r.stderr[-5000:]}"
    py = home / "labkit-venv" / "bin" / "python"
    show = subprocess.run([str(py), "-m", "pip", "show", "-f", "labkit-robotics"], env=env, capture_output=True,
                          text=True, timeout=120)
    assert show.returncode == 0 and "Version: 0.1.0" in show.stdout, show.stdout + show.stderr
    location = re.search(r"^Location: (.*)$", show.stdout, re.M).group(1)
    assert location.startswith(str(home / "labkit-venv")), f"labkit went to {location}, not the README's venv"
    assert "Editable project location" not in show.stdout               # the wheel, not the folder
    where = subprocess.run([str(py), "-c", "import labkit; print(labkit.__file__)"], env=env, cwd=home,
                           capture_output=True, text=True, timeout=120)
    assert where.stdout.strip().startswith(str(home / "labkit-venv")), where.stdout + where.stderr


def test_hardware_readme_venv_sees_the_apt_packages(ran):
    r, home, env = ran["hardware/README.md"]
    cfg = (home / "labkit-venv" / "pyvenv.cfg").read_text()
    assert "include-system-site-packages = true" in cfg          # python3-lgpio, python3-picamera2 from apt
    assert "pin backend" in r.stdout and "robot config" in r.stdout    # labkit doctor ran and reported


def test_an_extra_is_added_by_name_once_labkit_is_installed(ran):
    """README.md: ``pip install "labkit-robotics[speech]"`` works without labkit on any index."""
    r, home, env = ran["README.md"]
    pip = home / "labkit-venv" / "bin" / "pip"
    add = subprocess.run([str(pip), "install", "labkit-robotics[speech]"], env=env, capture_output=True,
                         text=True, timeout=300)
    assert add.returncode == 0, add.stdout[-2000:] + add.stderr[-2000:]


def test_cpu_torch_command_is_pyprojects_range_on_pytorchs_cpu_index():
    ml = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]["ml"]
    (torch_req,) = [packaging_req.Requirement(r) for r in ml if r.startswith("torch")]
    seen, students = 0, 0
    for readme in READMES:
        for c in install_commands(readme):
            if "download.pytorch.org" not in c:
                continue
            if re.match(STUDENT, c):                       # the CPU index beside PyPI, for the [student] extra
                students += 1
                continue
            m = re.fullmatch(r"(?:~/labkit-venv/bin/)?pip install --index-url (\S+) \"(torch[^\"]*)\"", c)
            assert m and m.group(1) == CPU_INDEX, c
            assert packaging_req.Requirement(m.group(2)).specifier == torch_req.specifier, (c, str(torch_req))
            seen += 1
    assert seen >= 2 and students == 1                 # README's and hardware/README.md's ml blocks; the students'
    assert Version("2.13.0") in torch_req.specifier    # the CPU build the suite runs on satisfies the range
    try:
        import torch
    except ImportError:
        return
    assert torch_req.specifier.contains(torch.__version__.split("+")[0]), torch.__version__


# -- constraints/no-cuda.txt, on fake wheels --------------------------------------------------------------

def _fake_wheel(where, name, version, requires=()):
    dist = f"{name.replace('-', '_')}-{version}"
    path = where / f"{dist}-py3-none-any.whl"
    meta = f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n" + "".join(f"Requires-Dist: {r}\n"
                                                                                for r in requires)
    files = {f"{name.replace('-', '_')}/__init__.py": "", f"{dist}.dist-info/METADATA": meta,
             f"{dist}.dist-info/WHEEL": "Wheel-Version: 1.0\nGenerator: test\nRoot-Is-Purelib: true\nTag: py3-none-any\n"}
    files[f"{dist}.dist-info/RECORD"] = "".join(f"{f},,\n" for f in files) + f"{dist}.dist-info/RECORD,,\n"
    with zipfile.ZipFile(path, "w") as z:
        for f, text in files.items():
            z.writestr(f, text)
    return path


def _constrained():
    return [ln.split("<")[0].strip() for ln in (ROOT / "constraints" / "no-cuda.txt").read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]


def _resolve(wheels, constrained, tmp_path):
    report = tmp_path / "report.json"
    cmd = [sys.executable, "-m", "pip", "install", "--dry-run", "--ignore-installed", "--no-index", "--find-links",
           str(wheels), "--report", str(report), "-q", "torch"]
    if constrained:
        cmd[4:4] = ["-c", str(ROOT / "constraints" / "no-cuda.txt")]
    env = dict(os.environ, PIP_CONFIG_FILE=os.devnull, PIP_DISABLE_PIP_VERSION_CHECK="1")
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
    got = {i["metadata"]["name"]: i["metadata"]["version"] for i in json.loads(report.read_text())["install"]} \
        if r.returncode == 0 else None
    return r, got


def test_the_constraint_file_names_what_cuda_builds_of_torch_need():
    names = _constrained()
    # what PyPI's CUDA torch builds require (the Requires-Dist of torch 2.10.0 and 2.14.1 for Linux)
    for needed in ("triton", "cuda-toolkit", "nvidia-cudnn-cu12", "nvidia-cudnn-cu13"):
        assert needed in names
    assert all(ln.endswith("<0") for ln in (ROOT / "constraints" / "no-cuda.txt").read_text().splitlines()
               if ln.strip() and not ln.startswith("#"))


@pytest.mark.parametrize("needs", _constrained())
def test_the_constraint_refuses_a_cuda_build_and_keeps_a_cpu_one(tmp_path, needs):
    wheels = tmp_path / "wheels"
    wheels.mkdir()
    _fake_wheel(wheels, "torch", "9.0.0", [f"{needs}>=1"])          # the newest: a CUDA build
    _fake_wheel(wheels, "torch", "8.0.0")                            # an older CPU build
    _fake_wheel(wheels, needs, "1.0.0")
    r, free = _resolve(wheels, False, tmp_path)
    assert free == {"torch": "9.0.0", needs: "1.0.0"}, r.stderr        # unconstrained pip takes the CUDA build
    r, kept = _resolve(wheels, True, tmp_path)
    assert kept == {"torch": "8.0.0"}, r.stderr                         # constrained: the CPU build


def test_the_constraint_fails_where_only_cuda_builds_exist(tmp_path):
    wheels = tmp_path / "wheels"
    wheels.mkdir()
    _fake_wheel(wheels, "torch", "9.0.0", ["nvidia-cudnn-cu13==9.24.0.43", "triton~=3.8.0"])
    _fake_wheel(wheels, "nvidia-cudnn-cu13", "9.24.0.43")
    _fake_wheel(wheels, "triton", "3.8.0")
    r, got = _resolve(wheels, True, tmp_path)
    assert got is None and r.returncode != 0
    assert "ResolutionImpossible" in r.stderr or "conflict" in r.stderr, r.stderr


# -- the students' extra ------------------------------------------------------------------------------------

def _optional():
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]


def _closure(extra, env):
    """``{name: Requirement}`` that ``labkit-robotics[extra]`` brings on the machine described by ``env``."""
    optional, out, todo = _optional(), {}, [extra]
    while todo:
        for spec in optional[todo.pop()]:
            req = packaging_req.Requirement(spec)
            if req.marker is not None and not req.marker.evaluate(env):
                continue
            if req.name == "labkit-robotics":
                todo.extend(req.extras)
            else:
                out[req.name] = req
    return out


#: marker environments of the machines the README names (platform_system, platform_machine as Python reports them)
MACHINES = {"linux-x86_64": ("Linux", "x86_64"), "windows-amd64": ("Windows", "AMD64"),
            "macos-arm64": ("Darwin", "arm64"), "macos-x86_64": ("Darwin", "x86_64"),
            "pi-aarch64": ("Linux", "aarch64"), "pi-armv7l": ("Linux", "armv7l")}


@pytest.mark.parametrize("machine", sorted(MACHINES))
def test_the_student_extra_brings_cpu_torch_on_a_laptop_and_none_on_a_pi(machine):
    system, arch = MACHINES[machine]
    env = {"platform_system": system, "platform_machine": arch, "sys_platform": system.lower(),
           "python_version": "3.11"}
    got = _closure("student", env)
    (ml_torch,) = [packaging_req.Requirement(r) for r in _optional()["ml"] if r.startswith("torch")]
    laptop = not machine.startswith("pi-")
    assert ("torch" in got) == laptop and ("onnx" in got) == laptop, sorted(got)
    if laptop:
        assert got["torch"].specifier == ml_torch.specifier          # one torch range: ml's
        assert Version("2.13.0") in got["torch"].specifier
    assert "jupyterlab" in got and not any(n.startswith(("nvidia", "triton")) for n in got)
    # every other extra a lab uses comes in whole, on every machine
    for extra in ("viz", "grading", "skills", "speech", "motion"):
        assert set(_closure(extra, env)) <= set(got), extra


def _installed_closure(names):
    """``names`` and every distribution they require, read from the installed packages' metadata."""
    from importlib import metadata

    norm = lambda n: re.sub(r"[-_.]+", "-", n).lower()
    seen, todo = set(), [norm(n) for n in names]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        try:
            requires = metadata.requires(name) or []
        except metadata.PackageNotFoundError:
            continue
        for spec in requires:
            req = packaging_req.Requirement(spec)
            if req.marker is None or req.marker.evaluate({"extra": ""}):
                todo.append(norm(req.name))
    return seen


#: imports labkit makes lazily that no lab needs on a laptop: the Pi's pins and camera (Raspberry Pi OS's
#: apt packages python3-lgpio and python3-picamera2), its microphone (the pi extra), the maker's wiring
#: drawings (dev)
NOT_FOR_THE_LABS = {"lgpio", "picamera2", "sounddevice", "graphviz"}


def test_the_student_extra_has_every_package_the_labs_import():
    """Each third-party import of a tutorial or an exercise, and each that labkit makes lazily (speech,
    ONNX export, t-SNE, progress bars, meshcat's transport), comes with labkit[student] on a laptop."""
    import json as _json
    from importlib import metadata

    dists = metadata.packages_distributions()
    core = [packaging_req.Requirement(r).name for r in
            tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]]
    student = _closure("student", {"platform_system": "Linux", "platform_machine": "x86_64",
                                   "sys_platform": "linux", "python_version": "3.11"})
    have = _installed_closure(core + sorted(student))
    imported = set()
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")) + sorted((ROOT / "exercises").glob("*.ipynb")):
        for cell in _json.loads(nb.read_text(encoding="utf-8"))["cells"]:
            if cell["cell_type"] == "code":
                imported |= set(re.findall(r"^\s*(?:from|import)\s+([A-Za-z_]\w*)", "".join(cell["source"]), re.M))
    lazy = set()
    for py in (ROOT / "labkit").rglob("*.py"):                   # the imports labkit marks "# lazy: ..."
        lazy |= set(re.findall(r"^\s*(?:from|import)\s+([A-Za-z_]\w*)[^\n]*# lazy", py.read_text(), re.M))
    assert {"torch", "cv2", "matplotlib"} <= imported and {"pocketsphinx", "sklearn", "control"} <= lazy
    missing = {}
    for name in sorted(imported | lazy - NOT_FOR_THE_LABS):
        if name in sys.stdlib_module_names or name == "labkit":
            continue
        found = dists.get(name)
        if not found:
            missing[name] = "not installed here either"
        elif not any(re.sub(r"[-_.]+", "-", d).lower() in have for d in found):
            missing[name] = found
    assert not missing, f"imported by the labs (or lazily by labkit) but not brought by [student]: {missing}"
