#!/bin/bash
# A robustness campaign on a Slurm cluster (docs/campaign.md "Execution").
# Submit from a folder every node sees (a shared file system): the journals and
# results go to $OUT, and a job that is cut off (time limit, preemption) is
# resumed by submitting the same script again: every rank reads all journals
# in $OUT first and flies only what none of them holds.
#
#   sbatch --export=ALL,SPEC=data/campaigns/section54_line.json,GAINS=flight_test_2d.json,OUT=campaign_out docs/campaign.sbatch
#
#SBATCH --job-name=hfc-campaign
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=32
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --output=hfc-campaign-%j.out
set -euo pipefail
: "${SPEC:?set SPEC (the campaign spec)}" "${GAINS:?set GAINS (the exported gain set)}" "${OUT:?set OUT (a shared folder)}"
# One MPI rank per node, one thread per allocated core (threads share a node's memory; ranks do not).
srun --mpi=pmix hfc-campaign "$SPEC" --gains "$GAINS" --out "$OUT" --threads "${SLURM_CPUS_PER_TASK}"
# Exit status: 0 cleared (or no criteria), 1 not cleared or not finished (resubmit to finish).
