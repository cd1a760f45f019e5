#!/bin/bash
# Written by tessera: 5 run(s) of tessera-test, one per task of a Slurm job array.
# Each task runs the command of its line in tasks.tsv (or `tessera resume` when its
# run directory holds an unfinished run) and leaves done.json there when it ends.
# Submit them all with `sbatch sweep.sbatch`, or some: `sbatch --array=3,5 sweep.sbatch`.
# The time limit of each task: as given (--time).
#SBATCH --job-name=tessera-test
#SBATCH --array=0-4%2
#SBATCH --cpus-per-task=1
#SBATCH --time=0-00:10:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=/home/me/project/sweep/slurm/%A_%a.out
#SBATCH --chdir=/home/me/project/sweep

set -u
tasks='/home/me/project/sweep/tasks.tsv'
tessera='/home/me/.cargo/bin/tessera'
task=${SLURM_ARRAY_TASK_ID:?this script runs as a task of a job array}
line=$(awk -F '\t' -v i="$task" '$1 == i { print; exit }' "$tasks")
if [ -z "$line" ]; then
    echo "tessera-slurm: no task $task in $tasks" >&2
    exit 2
fi
dir=$(printf '%s\n' "$line" | cut -f 2)
command=$(printf '%s\n' "$line" | cut -f 3)
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
echo "tessera-slurm: task $task (job ${SLURM_JOB_ID:-?}, restart ${SLURM_RESTART_COUNT:-0}) on $(hostname): $dir" >&2
if grep -qs '"status": "finished"' "$dir/done.json"; then
    echo "tessera-slurm: $dir is finished already" >&2
    exit 0
fi
# The shell becomes tessera (exec): SIGTERM (the time limit, preemption,
# scancel) reaches it directly; it writes a checkpoint, exits with 75 and
# leaves done.json, and the task ends with it.
if [ -f "$dir/resume.json" ]; then
    echo "tessera-slurm: resuming the unfinished run in $dir" >&2
    exec "$tessera" resume "$dir"
fi
eval "exec $command"
