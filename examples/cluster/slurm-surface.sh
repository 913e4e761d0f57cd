#!/bin/bash
# An action surface as a Slurm job array: one shard per array task, then one merge job.
# (An example, not run by the tests.) Submit with:
#   jobid=$(sbatch --parsable slurm-surface.sh)
#   sbatch --dependency=afterok:$jobid --wrap 'bristle merge surface.csv shards/surface_*.csv'
#
#SBATCH --job-name=bristle-surface
#SBATCH --array=1-64
#SBATCH --cpus-per-task=8
#SBATCH --time=01:00:00
#SBATCH --output=shards/%x_%a.log
set -euo pipefail
N=64                                # the number of shards = the array's size
K=${SLURM_ARRAY_TASK_ID}            # 1..N (the array above starts at 1)
mkdir -p shards
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK}
# Every task runs the same grid and parameters; only --shard differs. Each writes
# shards/surface_K.csv and its sidecar shards/surface_K.json (the row range); an
# interrupted task leaves no file, so a rerun of the task is safe.
bristle surface --params tire.toml \
    --sx -0.5:0.5:1001 --sy -0.5:0.5:1001 --gamma-deg -6:6:13 \
    --engine cpu --quiet \
    --shard "${K}/${N}" --out "shards/surface_${K}.csv"
