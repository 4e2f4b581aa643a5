#!/bin/bash
# A DenseReward dataset over MPI ranks: each rank makes one shard (--shard mpi reads the rank and
# world size the launcher sets), then rank-independent merge joins them.
#   tools/cluster/generate_mpi.sh 8 configs/all_modes.yaml /shared/dataset 26579
set -euo pipefail
ranks=$1 config=$2 out=$3 episodes=${4:-26579}
mpirun -n "$ranks" densereward generate "$config" --episodes "$episodes" --no-previews --shard mpi --out "$out"
densereward merge "$out" --out "$out/merged"
