#!/usr/bin/env bash
# Grade a class as a Slurm job array: task K of N grades the K-th shard of the submissions
# (round-robin over the sorted paths, the same split on every machine), then one merge.
#
#   sbatch --wait --array=1-8 examples/slurm/grade-array.sbatch SOLUTION.ipynb SUBMISSIONS/ 8 shards
#   labkit grade merge shards/shard{1..8}.json --out grades.csv
#
# The merged grades.csv is byte for byte the grades.csv of one unsharded `labkit grade`.
# Name the shards in the merge (shard{1..8}.json, not shard*.json): a task that died before
# writing its table is then an error ("no such file"), not a class with students missing.
# Arguments, or the environment (sbatch passes it on):
#   SOLUTION     LABKIT_SOLUTION     the solution notebook
#   SUBMISSIONS  LABKIT_SUBMISSIONS  folder of submissions (or one notebook)
#   N            LABKIT_SHARDS       number of shards; default: the array's size, if it is 1-N.
#                                    Give it to rerun some tasks: sbatch --array=3,5 ... SOL SUBS 8
#   OUT_DIR      LABKIT_OUT_DIR      where shardK.csv and shardK.json go (default: shards)
#   LABKIT       the labkit command (default: `labkit` on PATH, e.g. a venv's bin/labkit)
#   LABKIT_GRADE_ARGS  more options for labkit grade, e.g. "--timeout 60 --memory-mb 4096"
# Each task grades with --jobs ${SLURM_CPUS_PER_TASK} kernels at once (1 unless --cpus-per-task).
# Relative paths are read from the folder sbatch was run in. A task exits with labkit grade's
# status: 0 all graded; 1 some submissions could not be read (they score 0, the log names them,
# the shard's table is complete) -- or labkit crashed (a traceback in the log); 2 an error
# (the log says which). `sbatch --wait` exits with the highest status of the tasks.
#
#SBATCH --job-name=labkit-grade
#SBATCH --array=1-8
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=labkit-grade-%A_%a.out
set -u

solution=${1:-${LABKIT_SOLUTION:-}}
submissions=${2:-${LABKIT_SUBMISSIONS:-}}
shards=${3:-${LABKIT_SHARDS:-}}
out_dir=${4:-${LABKIT_OUT_DIR:-shards}}
labkit=${LABKIT:-labkit}

fail() { echo "grade-array: $*" >&2; exit 2; }
[ -n "$solution" ] && [ -n "$submissions" ] \
  || fail "usage: sbatch --array=1-N grade-array.sbatch SOLUTION.ipynb SUBMISSIONS/ [N [OUT_DIR]]"
k=${SLURM_ARRAY_TASK_ID:-}
[ -n "$k" ] || fail "SLURM_ARRAY_TASK_ID is not set: submit as a job array (sbatch --array=1-N)"
if [ -z "$shards" ]; then
  [ "${SLURM_ARRAY_TASK_MIN:-}" = 1 ] && [ "${SLURM_ARRAY_TASK_MAX:-}" = "${SLURM_ARRAY_TASK_COUNT:-}" ] \
    || fail "the array is not 1-N (${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?}, ${SLURM_ARRAY_TASK_COUNT:-?} tasks): give N"
  shards=$SLURM_ARRAY_TASK_MAX
fi
command -v "$labkit" >/dev/null 2>&1 || fail "$labkit not found (set LABKIT=/path/to/venv/bin/labkit)"
mkdir -p "$out_dir" || fail "cannot create $out_dir"

echo "grade-array: job ${SLURM_ARRAY_JOB_ID:-?} task $k: shard $k/$shards of $submissions on $(hostname -s)"
# shellcheck disable=SC2086  # LABKIT_GRADE_ARGS is a list of options
exec "$labkit" grade "$solution" "$submissions" --shard "$k/$shards" --out "$out_dir/shard$k.csv" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet ${LABKIT_GRADE_ARGS:-}
