#!/usr/bin/env bash
# A throwaway one-node Slurm cluster on this machine, to try examples/slurm/grade-array.sbatch
# by hand (tests/test_slurm.py uses it too):
#
#   sudo tools/slurm-single-node.sh start /tmp/slurm    # prints: export SLURM_CONF=/tmp/slurm/slurm.conf
#   export SLURM_CONF=/tmp/slurm/slurm.conf
#   mkdir -p logs && sbatch --wait --array=1-8 -o 'logs/%A_%a.out' \
#       examples/slurm/grade-array.sbatch SOLUTION.ipynb submissions/ 8 shards/
#   labkit grade merge shards/shard{1..8}.json --out grades.csv
#   sudo tools/slurm-single-node.sh stop /tmp/slurm
#
# Needs root and Debian's slurm-wlm and munge (tools/system-deps.sh installs them).
# Everything lives in DIR: slurm.conf, state, spool, logs, pid files, and a munged of its own
# (user munge, socket DIR/munge/munge.socket, key /etc/munge/munge.key: created if missing,
# owned by munge, mode 0400). A munged or Slurm already running on this machine is not touched.
# slurmctld and slurmd run as root (SlurmUser=root) as background daemons: one node with the
# machine's real CPUs and memory, one partition, no accounting, no cgroups.
# start and stop are idempotent; on failure they say why (and show the end of the daemon's log).
# Environment: SLURMCTLD_PORT (6817) and SLURMD_PORT (6818) choose other ports; MUNGE_KEY the key.
# DIR and the folders above it must be open (x) to user munge: /tmp/NAME is fine.
set -u
PATH=/usr/sbin:/usr/bin:/sbin:/bin:$PATH

die() { echo "slurm-single-node: $*" >&2; exit 1; }
say() { echo "slurm-single-node: $*"; }
usage() { echo "usage: $0 start DIR | stop DIR | status DIR" >&2; exit 2; }

[ $# -eq 2 ] || usage
cmd=$1
case "$cmd" in
  start) mkdir -p "$2" 2>/dev/null || die "cannot create $2" ;;
  stop|status) [ -d "$2" ] || { say "nothing in $2 (not running)"; exit 0; } ;;
  *) usage ;;
esac
DIR=$(cd "$2" && pwd -P) || die "cannot enter $2"
CONF=$DIR/slurm.conf
export SLURM_CONF=$CONF
MUNGE_KEY=${MUNGE_KEY:-/etc/munge/munge.key}
MUNGE_DIR=$DIR/munge
MUNGE_SOCKET=$MUNGE_DIR/munge.socket
CTLD_PORT=${SLURMCTLD_PORT:-6817}
D_PORT=${SLURMD_PORT:-6818}

alive() {  # the pid in FILE, if that process lives and is called NAME (a reused pid is not ours)
  local pid
  pid=$(cat "$1" 2>/dev/null) || return 1
  [ -n "$pid" ] && [ "$(cat /proc/"$pid"/comm 2>/dev/null)" = "$2" ] \
    && ! grep -q '^State:.*Z' /proc/"$pid"/status 2>/dev/null && echo "$pid"
}

end() {  # stop the process of pid FILE called NAME: SIGTERM, 15 s, then SIGKILL
  local pid i
  pid=$(alive "$1" "$2") || { rm -f "$1"; return 0; }
  kill -TERM "$pid" 2>/dev/null
  for i in $(seq 150); do alive "$1" "$2" >/dev/null || break; sleep 0.1; done
  if alive "$1" "$2" >/dev/null; then
    echo "slurm-single-node: $2 (pid $pid) ignored SIGTERM; killing it" >&2
    kill -KILL "$pid" 2>/dev/null; sleep 0.5
  fi
  rm -f "$1"
}

ours() {  # this cluster's daemons and slurmstepds: DIR in their command line or environment
  local p
  for p in /proc/[0-9]*; do
    p=${p#/proc/}
    case "$(cat /proc/"$p"/comm 2>/dev/null)" in slurmctld|slurmscriptd|slurmd|slurmstepd|munged) ;; *) continue ;; esac
    grep -q '^State:.*Z' /proc/"$p"/status 2>/dev/null && continue
    { tr '\0' '\n' </proc/"$p"/cmdline; tr '\0' '\n' </proc/"$p"/environ; } 2>/dev/null | grep -qF -- "$DIR/" && echo "$p"
  done
}

munge_ok() { munge -n -S "$MUNGE_SOCKET" 2>/dev/null | unmunge -S "$MUNGE_SOCKET" >/dev/null 2>&1; }
port_busy() { timeout 2 bash -c ": </dev/tcp/127.0.0.1/$1" 2>/dev/null; }
tail_log() { [ -f "$1" ] && { echo "--- last lines of $1:" >&2; tail -n 15 "$1" >&2; }; return 0; }

stop() {
  local ids left p i
  if [ -f "$CONF" ] && alive "$DIR/slurmctld.pid" slurmctld >/dev/null; then
    ids=$(squeue -h -o %A 2>/dev/null)
    if [ -n "$ids" ]; then
      say "cancelling jobs: $(echo $ids)"
      # shellcheck disable=SC2086
      scancel $ids 2>/dev/null
      for i in $(seq 50); do [ -z "$(squeue -h -o %A 2>/dev/null)" ] && break; sleep 0.2; done
    fi
  fi
  end "$DIR/slurmd.pid" slurmd
  end "$DIR/slurmctld.pid" slurmctld
  for i in $(seq 50); do  # slurmstepd and job processes end on their own; wait up to 10 s
    left=$(ours | grep -v -x -e "$(cat "$MUNGE_DIR/munged.pid" 2>/dev/null || echo none)")
    [ -z "$left" ] && break; sleep 0.2
  done
  for p in $left; do
    echo "slurm-single-node: killing leftover $(tr '\0' ' ' </proc/"$p"/cmdline 2>/dev/null) (pid $p)" >&2
    kill -KILL "$p" 2>/dev/null
  done
  end "$MUNGE_DIR/munged.pid" munged
  find "$DIR" -type s -delete 2>/dev/null
  say "stopped (logs kept in $DIR/log)"
}

start_munge() {
  local i
  if alive "$MUNGE_DIR/munged.pid" munged >/dev/null && munge_ok; then return 0; fi
  end "$MUNGE_DIR/munged.pid" munged
  id munge >/dev/null 2>&1 || die "no user munge (is the munge package installed?)"
  if [ ! -f "$MUNGE_KEY" ]; then
    say "creating $MUNGE_KEY"
    mkdir -p "$(dirname "$MUNGE_KEY")"
    mungekey --create --keyfile="$MUNGE_KEY" 2>/dev/null \
      || dd if=/dev/urandom of="$MUNGE_KEY" bs=1024 count=1 status=none || die "cannot create $MUNGE_KEY"
    chown munge:munge "$MUNGE_KEY" && chmod 0400 "$MUNGE_KEY"
  fi
  mkdir -p "$MUNGE_DIR" && chown munge:munge "$MUNGE_DIR" && chmod 0711 "$MUNGE_DIR" && chmod go+x "$DIR"
  runuser -u munge -- test -x "$MUNGE_DIR" \
    || die "user munge cannot reach $MUNGE_DIR (a folder above it is closed to others): use a DIR under /tmp"
  runuser -u munge -- munged --socket="$MUNGE_SOCKET" --key-file="$MUNGE_KEY" --pid-file="$MUNGE_DIR/munged.pid" \
      --log-file="$MUNGE_DIR/munged.log" --seed-file="$MUNGE_DIR/munged.seed" 2>"$DIR/log/munged.err" \
    || { cat "$DIR/log/munged.err" >&2
         die "munged would not start ($MUNGE_KEY must be owned by munge, mode 0400 or 0600)"; }
  for i in $(seq 50); do munge_ok && break; sleep 0.1; done
  munge_ok || { tail_log "$MUNGE_DIR/munged.log"; die "munged started but does not answer on $MUNGE_SOCKET"; }
}

write_conf() {
  local host node
  host=$(hostname -s 2>/dev/null) || host=$(hostname | cut -d. -f1)
  [ -n "$host" ] || die "hostname -s printed nothing"
  # the node's real CPUs, sockets, cores, threads and memory, as slurmd itself sees them
  node=$(SLURM_CONF=/dev/null slurmd -C 2>/dev/null | grep '^NodeName=') || die "slurmd -C printed no NodeName line"
  node="NodeName=$host ${node#NodeName=* }"
  cat > "$CONF" <<EOF
# written by tools/slurm-single-node.sh: one node, one partition, no accounting, no cgroups
ClusterName=labkit
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$CTLD_PORT
SlurmdPort=$D_PORT
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
MpiDefault=none
SwitchType=switch/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MailProg=/bin/true
ReturnToService=2
InactiveLimit=0
KillWait=5
MinJobAge=300
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  echo "$host"
}

start() {
  local host p i state
  [ "$(id -u)" = 0 ] || die "needs root (slurmctld and slurmd run as SlurmUser=root; munged as user munge)"
  for p in slurmctld slurmd slurmstepd sbatch squeue sinfo scontrol scancel munged munge unmunge runuser; do
    command -v "$p" >/dev/null 2>&1 || die "$p not found: install Debian's slurm-wlm and munge (tools/system-deps.sh does)"
  done
  if [ -f "$CONF" ] && alive "$DIR/slurmctld.pid" slurmctld >/dev/null && alive "$DIR/slurmd.pid" slurmd >/dev/null \
     && munge_ok && scontrol ping >/dev/null 2>&1; then
    say "already running"; echo "export SLURM_CONF=$CONF"; return 0
  fi
  stop >/dev/null 2>&1  # what is left of an earlier start
  mkdir -p "$DIR/state" "$DIR/spool" "$DIR/log"
  for p in "$CTLD_PORT" "$D_PORT"; do
    port_busy "$p" && die "port $p on 127.0.0.1 is in use (another Slurm?): choose others with SLURMCTLD_PORT, SLURMD_PORT"
  done
  start_munge
  host=$(write_conf) || { stop >/dev/null 2>&1; exit 1; }
  if ! slurmctld -c -f "$CONF" 2>"$DIR/log/slurmctld.err"; then
    cat "$DIR/log/slurmctld.err" >&2; tail_log "$DIR/log/slurmctld.log"; stop >/dev/null 2>&1
    die "slurmctld would not start"
  fi
  if ! slurmd -f "$CONF" 2>"$DIR/log/slurmd.err"; then
    cat "$DIR/log/slurmd.err" >&2; tail_log "$DIR/log/slurmd.log"; stop >/dev/null 2>&1
    die "slurmd would not start"
  fi
  state=""
  for i in $(seq 150); do  # up to 30 s for the node to register
    state=$(sinfo -h -N -n "$host" -o %T 2>/dev/null)
    case "$state" in idle*|mixed*|allocated*) break ;; esac
    alive "$DIR/slurmctld.pid" slurmctld >/dev/null && alive "$DIR/slurmd.pid" slurmd >/dev/null || break
    sleep 0.2
  done
  case "$state" in
    idle*|mixed*|allocated*) ;;
    *) tail_log "$DIR/log/slurmctld.log"; tail_log "$DIR/log/slurmd.log"; stop >/dev/null 2>&1
       die "node $host did not come up (state: ${state:-none}; the logs are above)" ;;
  esac
  say "running: node $host ($(grep -o 'CPUs=[0-9]*' "$CONF"), $(grep -o 'RealMemory=[0-9]*' "$CONF") MB), partition main"
  echo "export SLURM_CONF=$CONF"
}

status() {
  local ok=0
  [ -f "$CONF" ] || { echo "not running (no $CONF)"; return 1; }
  alive "$DIR/slurmctld.pid" slurmctld >/dev/null || { echo "slurmctld not running"; ok=1; }
  alive "$DIR/slurmd.pid" slurmd >/dev/null || { echo "slurmd not running"; ok=1; }
  munge_ok || { echo "munged not answering on $MUNGE_SOCKET"; ok=1; }
  [ $ok = 0 ] && sinfo && squeue
  return $ok
}

case "$cmd" in
  start) start ;;
  stop) [ "$(id -u)" = 0 ] || die "needs root to stop daemons that run as root"; stop ;;
  status) status ;;
esac
