#!/usr/bin/env bash
# A campaign of many quadtune runs (problems, seeds, gain sets) as one Slurm job array, resumable by
# submitting it again (docs/validation.md §6). Tried under Slurm 22.05 (Debian 12's slurm-wlm, one node,
# OpenMPI 4.1): an array of a validate and a tune over 2 tasks each gave the files of plain runs byte for
# byte; a resubmission skipped both; a tune cancelled with `scancel --signal=TERM` wrote its best so far
# (exit 143) and, submitted again, resumed to the uninterrupted gains and checkpoint. Outside Slurm,
# `SLURM_ARRAY_TASK_ID=3 scripts/slurm_campaign.sh campaign.txt` runs line 3 the same way.
#
#   campaign.txt: one quadtune command line per line (without "quadtune"), each with its own --out DIR:
#     validate --gains g/a.yaml --problem dclipid_paper --samples 100000 --seed 1 --out out/a-1
#     tune --problem cascade_paper --seed 7 --out out/tune-7
#   sbatch --array=0-$(( $(wc -l < campaign.txt) - 1 ))%16 --ntasks=8 --time=02:00:00 \
#          scripts/slurm_campaign.sh campaign.txt
#
# Task i runs line i (0-based) over the task's --ntasks ranks (srun --mpi=pmix, or the plugin named by
# QUADTUNE_SRUN_MPI: without one, srun's tasks are not one MPI job and quadtune refuses them; validate shares its cases out,
# docs/validation.md §5, tune the runs of each evaluation, §7; other commands need --ntasks=1). Resume: a line whose DIR/summary.json exists (for
# tune: one not marked interrupted) is done and is skipped (outputs are renamed into place only when
# complete); a tune with DIR/checkpoint.csv continues with --resume (bit-identical to an uninterrupted
# run); anything else starts afresh with --force (a validate killed midway wrote no file).
#SBATCH --job-name=quadtune-campaign
#SBATCH --output=quadtune-%A_%a.log
#SBATCH --signal=TERM@120
set -euo pipefail

campaign=${1:?usage: slurm_campaign.sh CAMPAIGN.txt}
task=${SLURM_ARRAY_TASK_ID:?not an array task: set SLURM_ARRAY_TASK_ID}
quadtune=${QUADTUNE:-quadtune}

line=$(sed -n "$((task + 1))p" "$campaign")
[ -n "$line" ] || { echo "slurm_campaign: $campaign has no line $task" >&2; exit 2; }
read -r -a args <<< "$line"
out=""
for ((i = 0; i + 1 < ${#args[@]}; ++i)); do
  if [ "${args[i]}" = "--out" ]; then out=${args[i + 1]}; fi
done
[ -n "$out" ] || { echo "slurm_campaign: line $task has no --out DIR: $line" >&2; exit 2; }

# Done: a summary, and for tune not one marked interrupted (SIGTERM at the time limit writes the best so far).
if [ -f "$out/summary.json" ] && { [ "${args[0]}" != "tune" ] || grep -q '"interrupted":false' "$out/summary.json"; }; then
  echo "slurm_campaign: task $task done before ($out/summary.json): skipped" >&2
  exit 0
fi
if [ "${args[0]}" = "tune" ] && [ -f "$out/checkpoint.csv" ]; then
  args+=(--resume)
else
  args+=(--force)
fi
launch=()
if [ -n "${SLURM_JOB_ID:-}" ]; then launch=(srun "--mpi=${QUADTUNE_SRUN_MPI:-pmix}"); fi
echo "slurm_campaign: task $task: ${launch[*]} $quadtune ${args[*]}" >&2
exec "${launch[@]}" "$quadtune" "${args[@]}"
