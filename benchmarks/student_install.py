"""README.md's student install, measured: what it downloads, the venv it leaves, how long it takes.

    .venv/bin/python benchmarks/labs.py --install [--torch torch==2.13.0 --no-torch-index]
    .venv/bin/python benchmarks/student_install.py [the same options]

Builds the wheel (``./run wheel``), makes a fresh venv in an empty temporary folder outside the
repository and runs the ``pip install ...[student]`` line of README.md's *For students* as written
there (the wheel and ``constraints/no-cuda.txt`` given by their paths), with pip's cache in an
empty folder of its own, so every package is downloaded. Prints the download (the files that
install fetched, gathered again from that cache by ``pip download``), the venv (``du``), the wall
time and the CPU time of pip and its children, against the targets of issue 24: a venv of at
most 1.5 GiB, an install of at most 180 s. On a shared machine the wall time includes waiting for
a core: the load average is printed beside it, and the CPU time is what the install itself costs.

Where PyTorch's CPU index cannot be reached (a machine that reaches PyPI only),
``--no-torch-index`` drops the command's ``--extra-index-url`` and ``--torch torch==2.13.0`` adds
that requirement, so pip takes the same CPU build from its other sources (a local wheel folder in
its configuration); the table says which was used. Exit status 1 when the install fails or
misses a target.
"""

import argparse
import os
import re
import resource
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
VENV_TARGET_MIB = 1536.0
TIME_TARGET_S = 180.0
CPU_INDEX = "https://download.pytorch.org/whl/cpu"


def readme_command():
    """The student's ``pip install`` line of README.md, as a list of arguments."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    students = text[text.index("## For students"):]
    line = re.search(r"^pip install .*\[student\]\"$", students, re.M)
    if line is None:
        raise SystemExit("README.md's 'For students' has no 'pip install ...[student]' line")
    return shlex.split(line.group(0))


def _mib(path):
    out = subprocess.run(["du", "-sk", str(path)], capture_output=True, text=True, check=True).stdout
    return int(out.split()[0]) / 1024


def _cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def measure(torch=None, torch_index=True):
    """Install the student set in a fresh venv; returns a dict of the measurements."""
    built = subprocess.run(["./run", "wheel"], cwd=ROOT, capture_output=True, text=True, check=True)
    wheel = ROOT / built.stdout.strip().splitlines()[-1]
    args = readme_command()[2:]                                   # after "pip install"
    args = [f"{wheel}[student]" if a.startswith("dist/") and a.endswith("[student]") else
            str(ROOT / a) if a == "constraints/no-cuda.txt" else a for a in args]
    if not torch_index:
        at = args.index("--extra-index-url")
        del args[at:at + 2]
    if torch:
        args.append(torch)
    work = Path(tempfile.mkdtemp(prefix="labkit-bench-install-"))
    try:
        venv, cache = work / "venv", work / "pip-cache"
        base = getattr(sys, "_base_executable", None) or sys.executable
        subprocess.run([base, "-m", "venv", str(venv)], check=True)
        env = {k: v for k, v in os.environ.items() if k not in ("PIP_NO_CACHE_DIR", "VIRTUAL_ENV", "PYTHONPATH")}
        env.update(PIP_CACHE_DIR=str(cache), PIP_DISABLE_PIP_VERSION_CHECK="1")
        pip = [str(venv / "bin" / "python"), "-m", "pip"]
        cpu, t0 = _cpu(), time.monotonic()
        r = subprocess.run(pip + ["install", "-q"] + args, cwd=work, env=env, capture_output=True, text=True)
        wall, cpu = time.monotonic() - t0, _cpu() - cpu
        load = os.getloadavg()[0]
        if r.returncode:
            return {"error": (r.stdout + r.stderr).strip()[-2000:], "args": args}
        venv_mib = _mib(venv)
        dl = work / "download"
        got = subprocess.run(pip + ["download", "-q", "-d", str(dl)] + [a for a in args if a != "--no-compile"],
                             cwd=work, env=env, capture_output=True, text=True)
        files = sorted(dl.iterdir()) if got.returncode == 0 else []
        torch_files = [f for f in files if f.name.startswith("torch-")]
        return {"args": args, "wall_s": wall, "cpu_s": cpu, "load": load, "venv_mib": venv_mib,
                "download_mib": sum(f.stat().st_size for f in files) / 2**20, "files": len(files),
                "torch": torch_files[0].name if torch_files else "none",
                "cuda": sorted(f.name for f in files if f.name.startswith(("nvidia", "triton", "cuda")))}
    finally:
        shutil.rmtree(work, ignore_errors=True)


def report(m, torch=None, torch_index=True):
    """Print the table of :func:`measure`'s result; returns the exit status."""
    print(f"README.md's student install ({sys.platform}, {os.uname().machine}, Python "
          f"{sys.version_info.major}.{sys.version_info.minor}, {os.cpu_count()} cores); targets: venv <= "
          f"{VENV_TARGET_MIB / 1024:.1f} GiB, install <= {TIME_TARGET_S:.0f} s")
    print("pip install " + " ".join(shlex.quote(a) for a in m["args"]))
    if not torch_index:
        print(f"  (PyTorch's CPU index left out: unreachable here; {torch or 'torch'} from pip's other sources)")
    if "error" in m:
        print(f"FAILED: {m['error']}")
        return 1
    head = f"{'download MiB':>12} {'files':>6} {'venv MiB':>9} {'wall s':>7} {'CPU s':>6} {'load':>5}  torch"
    print(head)
    print("-" * len(head))
    print(f"{m['download_mib']:>12.0f} {m['files']:>6} {m['venv_mib']:>9.0f} {m['wall_s']:>7.0f} {m['cpu_s']:>6.0f} "
          f"{m['load']:>5.1f}  {m['torch']}")
    missed = []
    if m["venv_mib"] > VENV_TARGET_MIB:
        missed.append(f"venv {m['venv_mib']:.0f} MiB > {VENV_TARGET_MIB:.0f} MiB")
    if m["wall_s"] > TIME_TARGET_S:
        missed.append(f"install {m['wall_s']:.0f} s > {TIME_TARGET_S:.0f} s (CPU {m['cpu_s']:.0f} s, load "
                      f"{m['load']:.1f} on {os.cpu_count()} cores)")
    if m["cuda"]:
        missed.append("CUDA packages downloaded: " + ", ".join(m["cuda"]))
    print("missed: " + "; ".join(missed) if missed else "all targets met")
    return 1 if missed else 0


def add_options(ap):
    """The options of the install measurement, on an argparse parser (shared with labs.py)."""
    ap.add_argument("--torch", metavar="REQUIREMENT", help="also install this torch requirement (torch==2.13.0)")
    ap.add_argument("--no-torch-index", action="store_true",
                    help=f"leave out the command's --extra-index-url {CPU_INDEX} (unreachable here)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_options(ap)
    args = ap.parse_args(argv)
    return report(measure(args.torch, not args.no_torch_index), args.torch, not args.no_torch_index)


if __name__ == "__main__":
    sys.exit(main())
