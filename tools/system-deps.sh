#!/usr/bin/env bash
# System packages the full test suite uses, installed with apt when missing:
#   chromium   the visualiser's browser test renders exported HTML headless
#   chromium-driver  chromedriver, through which tests/test_jupyterlab_browser.py drives that
#              chromium (selenium) in a real JupyterLab
#   espeak-ng  synthesises the speech the keyword-spotting tests listen to
#   bubblewrap the sandbox every grading kernel runs in (labkit grade refuses to run without it)
#   slurm-wlm  with munge: the one-node Slurm cluster (tools/slurm-single-node.sh) on which
#   munge      tests/test_slurm.py runs the README's job array (examples/slurm/grade-array.sbatch)
#   openscad   exports both robots' printed parts (labkit cad ROBOT; tests/test_hardware_cad.py, test_hardware_cad_arm.py)
#   xvfb       with xauth: a headless X display for openscad's PNG preview of the assembly (xvfb-run)
#   graphviz   its dot program lays out and renders the wiring diagrams (labkit wiring, labkit/maker/wiring.py)
#   mmdebstrap unpacks the Raspberry Pi OS Bookworm (Debian 12 arm64) userland that tests/test_pi_emulated.py
#   qemu-user-static  runs labkit in, under user-mode emulation (tools/pi_userland.py; bubblewrap makes it the root)
# Runs apt only as root (CI) or with passwordless sudo; otherwise it says what is missing
# and the tests that need it skip with that reason (outside CI).
set -u
need=()
command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1 || need+=(chromium)
command -v chromedriver >/dev/null 2>&1 || [ -x /usr/lib/chromium/chromedriver ] || need+=(chromium-driver)
command -v espeak-ng >/dev/null 2>&1 || need+=(espeak-ng)
command -v bwrap >/dev/null 2>&1 || need+=(bubblewrap)
# slurmctld, slurmd and munged live in /usr/sbin, which a user's PATH may not have
for p in slurmctld slurmd sbatch; do
  command -v $p >/dev/null 2>&1 || [ -x /usr/sbin/$p ] || { need+=(slurm-wlm); break; }
done
command -v munged >/dev/null 2>&1 || [ -x /usr/sbin/munged ] || need+=(munge)
command -v openscad >/dev/null 2>&1 || need+=(openscad)
command -v xvfb-run >/dev/null 2>&1 || need+=(xvfb)
command -v xauth >/dev/null 2>&1 || need+=(xauth)
command -v dot >/dev/null 2>&1 || need+=(graphviz)
command -v mmdebstrap >/dev/null 2>&1 || need+=(mmdebstrap)
{ command -v qemu-aarch64-static >/dev/null 2>&1 && [ -f /usr/lib/binfmt.d/qemu-aarch64.conf ]; } || need+=(qemu-user-static)
[ ${#need[@]} -eq 0 ] && exit 0
if [ "$(id -u)" = 0 ]; then SUDO=""; elif sudo -n true 2>/dev/null; then SUDO="sudo -n"; else
  echo "note: missing system packages: ${need[*]} (sudo apt-get install ${need[*]}); tests needing them will skip" >&2
  exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
  echo "note: no apt-get; install ${need[*]} with your package manager" >&2; exit 0
fi
echo "==> installing system packages: ${need[*]}"
$SUDO apt-get update -qq >/dev/null 2>&1
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null 2>&1 \
  || echo "note: apt-get could not install ${need[*]}" >&2
exit 0
