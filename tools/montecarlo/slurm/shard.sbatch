#!/usr/bin/env bash
# One shard of a campaign (qrecover-campaign submits it as an array: task id = shard index). The
# shard file appears only once complete: a task that dies leaves no file the merge would take.
set -euo pipefail
# shellcheck source=tools/montecarlo/slurm/example.conf
source "$QRECOVER_CAMPAIGN"
k=$SLURM_ARRAY_TASK_ID
file="$OUT/shard-$k-of-$SHARDS.shard"
vehicle=()
[ "$VEHICLE" = nominal ] && vehicle=(--nominal)
"$MONTECARLO" --runs "$RUNS" --no-collision-runs "$NO_COLLISION_RUNS" --seed "$SEED" \
  "${vehicle[@]}" --threads "$THREADS" --shard "$k/$SHARDS" --shard-file "$file.partial"
mv "$file.partial" "$file"
