"""The README's cluster example, run for real: a Slurm job array grades shards, a merge joins them.

A one-node Slurm cluster (Debian's slurm-wlm and munge) is started by
``tools/slurm-single-node.sh start DIR`` and always stopped afterwards; then
``sbatch --wait --array=1-4 examples/slurm/grade-array.sbatch`` grades the
fixture lab's submissions in four shards (each task with the default
bubblewrap sandbox), ``labkit grade merge`` joins them, and the merged
grades.csv must be byte for byte the grades.csv of one unsharded
``labkit grade``.

Needs root: slurmctld and slurmd run as root, and the cluster has a munged of
its own (user munge, socket in the cluster's folder; a munged or Slurm already
running on the machine is not touched). Skips, with the reason, when not root
or when Slurm or munge is missing; under CI (env CI=true) a missing Slurm
fails: tools/system-deps.sh installs it. The ports are free ones picked here,
so a second run at the same time does not collide.
"""

import glob
import json
import os
import shutil
import socket
import stat
import subprocess
import sys
import tempfile

import pytest

pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

from grading_helpers import LIMIT_ARGS, crafted, make_course, write_submission  # noqa: E402

from labkit.grading import grade as grd  # noqa: E402
from labkit.grading.results import shard  # noqa: E402

CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLUSTER = os.path.join(REPO, "tools", "slurm-single-node.sh")
JOB = os.path.join(REPO, "examples", "slurm", "grade-array.sbatch")
LABKIT = os.path.join(os.path.dirname(sys.executable), "labkit")  # the venv's, by absolute path
SEARCH = os.pathsep.join([os.environ.get("PATH", ""), "/usr/sbin", "/usr/bin", "/sbin", "/bin"])
# quick submissions only (no timeouts): four graded in kernels, one unreadable
NAMES = ["correct", "partly_wrong", "untouched", "syntax_error", "missing_answer", "malformed"]
SHARDS = 4


def _need():
    if os.name != "posix" or os.geteuid() != 0:
        pytest.skip("needs root: slurmctld and slurmd run as root (sudo tools/slurm-single-node.sh start DIR "
                    "runs the same cluster by hand)")
    missing = [p for p in ("slurmctld", "slurmd", "slurmstepd", "sbatch", "scontrol", "munged", "munge")
               if shutil.which(p, path=SEARCH) is None]
    if missing:
        msg = (f"Slurm is not installed ({', '.join(missing)} missing): tools/system-deps.sh, or "
               "apt-get install slurm-wlm munge")
        if CI:
            pytest.fail("CI=true but " + msg)
        pytest.skip(msg)


def _free_ports(n):
    socks = [socket.socket() for _ in range(n)]
    try:
        for s in socks:
            s.bind(("127.0.0.1", 0))
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


def _processes_of(folder):
    """``{pid: command}`` of live processes with ``folder`` in their command line or environment."""
    found = {}
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/stat", "rb") as f:
                if f.read().rsplit(b")", 1)[1][1:2] == b"Z":
                    continue
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read()
            with open(f"/proc/{pid}/environ", "rb") as f:
                env = f.read()
        except OSError:
            continue
        if (folder + "/").encode() in cmd + env:
            found[int(pid)] = cmd.replace(b"\0", b" ").decode(errors="replace").strip()
    return found


def _logs(folder):
    text = []
    for path in sorted(glob.glob(os.path.join(folder, "log", "*")) + glob.glob(os.path.join(folder, "munge", "*.log"))):
        with open(path, errors="replace") as f:
            text.append(f"--- {path}:\n" + "".join(f.readlines()[-20:]))
    return "\n".join(text)


@pytest.fixture(scope="module")
def cluster():
    """(SLURM_CONF, env, folder) of a running one-node cluster; afterwards nothing of it is left."""
    _need()
    folder = tempfile.mkdtemp(prefix="labkit-slurm-", dir="/tmp")  # short (Slurm's sockets live in it), open to munge
    ctld, slurmd = _free_ports(2)
    env = dict(os.environ, PATH=SEARCH, SLURMCTLD_PORT=str(ctld), SLURMD_PORT=str(slurmd))
    try:
        r = subprocess.run(["bash", CLUSTER, "start", folder], capture_output=True, text=True, env=env, timeout=90)
        assert r.returncode == 0, f"slurm-single-node.sh start failed:\n{r.stdout}{r.stderr}\n{_logs(folder)}"
        conf = os.path.join(folder, "slurm.conf")
        yield conf, dict(env, SLURM_CONF=conf), folder
    finally:
        r = subprocess.run(["bash", CLUSTER, "stop", folder], capture_output=True, text=True, env=env, timeout=90)
        left = _processes_of(folder)
        sockets = [os.path.join(d, f) for d, _, files in os.walk(folder) for f in files
                   if stat.S_ISSOCK(os.lstat(os.path.join(d, f)).st_mode)]
        logs = _logs(folder)
        shutil.rmtree(folder, ignore_errors=True)
        assert r.returncode == 0, f"slurm-single-node.sh stop failed:\n{r.stdout}{r.stderr}\n{logs}"
        assert not left, f"processes left after stop: {left}"
        assert not sockets, f"sockets left after stop: {sockets}"


@pytest.fixture(scope="module")
def lab_class(tmp_path_factory):
    root = tmp_path_factory.mktemp("slurm_class")
    solution, exercise, other = make_course(str(root))
    lab = grd.Lab(solution)
    subs = crafted(exercise, other, {q.grade_id: q.points for q in lab.questions})
    folder = root / "submissions"
    folder.mkdir()
    for name in NAMES:
        write_submission(str(folder), name, subs[name][0])
    return root, solution, folder


def test_job_array_merges_to_the_one_machine_table(cluster, lab_class):
    _, env, cluster_dir = cluster
    root, solution, folder = lab_class
    grade_args = LIMIT_ARGS

    (root / "logs").mkdir()
    job_env = dict(env, LABKIT=LABKIT, LABKIT_GRADE_ARGS=" ".join(grade_args), LABKIT_OUT_DIR=str(root / "shards"))
    # N (4) comes from the array's size, the output folder from LABKIT_OUT_DIR
    argv = ["sbatch", "--wait", "--parsable", f"--array=1-{SHARDS}", "--time=5",
            "--output", str(root / "logs" / "%A_%a.out"), JOB, solution, str(folder)]
    sbatch = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=job_env,
                              cwd=str(root))
    try:
        # meanwhile, one machine without Slurm (sbatch --wait polls at 2, 10, 42, 74 ... s)
        one = root / "one" / "grades.csv"
        r = subprocess.run([LABKIT, "grade", solution, str(folder), "--out", str(one), "--quiet"] + grade_args,
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 1, r.stderr  # 1: malformed.ipynb could not be read (scored 0)
        out, err = sbatch.communicate(timeout=150)
    except BaseException:
        sbatch.kill()
        sbatch.communicate()
        subprocess.run(["scancel", "--full", "--user=root"], env=env, capture_output=True)
        raise
    logs = {}
    for path in sorted(glob.glob(str(root / "logs" / "*.out"))):
        with open(path) as f:
            logs[path] = f.read()
    paths = sorted(str(folder / f"{n}.ipynb") for n in NAMES)
    slices = {k: [os.path.splitext(os.path.basename(p))[0] for p in shard(paths, k, SHARDS)]
              for k in range(1, SHARDS + 1)}
    # labkit grade's status passes through: 1 for the shard holding the unreadable notebook
    status = {k: 1 if "malformed" in names else 0 for k, names in slices.items()}
    assert sbatch.returncode == max(status.values()), (
        f"sbatch --wait: {sbatch.returncode}\n{out}{err}\n{logs}\n{_logs(cluster_dir)}")
    job = out.strip().split(";")[0]

    # slurmctld's own record of the tasks (no accounting database: scontrol, within MinJobAge)
    show = subprocess.run(["scontrol", "-o", "show", "job", job], capture_output=True, text=True, env=env)
    tasks = {}
    for line in show.stdout.splitlines():
        fields = dict(f.split("=", 1) for f in line.split() if "=" in f)
        tasks[int(fields["ArrayTaskId"])] = (fields["JobState"], fields["ExitCode"])
    assert tasks == {k: ("FAILED" if rc else "COMPLETED", f"{rc}:0") for k, rc in status.items()}, show.stdout

    for k, names in slices.items():
        log = logs[str(root / "logs" / f"{job}_{k}.out")]
        assert f"task {k}: shard {k}/{SHARDS}" in log, log
        with open(root / "shards" / f"shard{k}.json") as f:
            table = json.load(f)
        assert table["sandbox"].startswith("bubblewrap"), table["sandbox"]  # graded in the sandbox under slurmd
        assert sorted(table["submissions"]) == sorted(names)
        with open(root / "shards" / f"shard{k}.csv") as f:
            assert len(f.readlines()) == 1 + len(names)

    merged = root / "grades.csv"
    r = subprocess.run([LABKIT, "grade", "merge"] + [str(root / "shards" / f"shard{k}.json") for k in slices]
                       + ["--out", str(merged)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert f"merged {SHARDS} table(s), {len(NAMES)} student(s)" in r.stdout
    assert merged.read_bytes() == one.read_bytes()
