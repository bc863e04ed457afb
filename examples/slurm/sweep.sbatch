#!/bin/bash
# A study on a Slurm cluster: one array task per shard of `chauffeur sweep`, then one job that
# merges the parts into the study's results.csv.
#
#   sbatch --array=1-16 examples/slurm/sweep.sbatch examples/stage3_10k.toml out/10k
#   sbatch --dependency=afterok:<the array's job id> --wrap \
#     "chauffeur merge out/10k/part-*/results.csv --out out/10k/results.csv"
#
# Each task writes its own folder (out/10k/part-K), resumes it if it was interrupted
# (`--resume`), and uses the cores Slurm gave it. `chauffeur merge` refuses parts of another
# study, a malformed row, or a set of parts that does not cover every run.
#SBATCH --job-name=chauffeur-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
study=${1:?usage: sbatch --array=1-N sweep.sbatch STUDY.toml OUT_DIR}
out=${2:?usage: sbatch --array=1-N sweep.sbatch STUDY.toml OUT_DIR}
k=${SLURM_ARRAY_TASK_ID:?run it as an array job: sbatch --array=1-N}
n=${SLURM_ARRAY_TASK_COUNT:?run it as an array job: sbatch --array=1-N}
part="$out/part-$k"
resume=()
if [ -f "$part/results.csv" ]; then resume=(--resume); fi
chauffeur sweep "$study" --shard "$k/$n" --threads "${SLURM_CPUS_PER_TASK:-1}" --out "$part" "${resume[@]}"
