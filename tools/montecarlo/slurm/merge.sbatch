#!/usr/bin/env bash
# The campaign's merge (qrecover-campaign submits it after the shards): the tables, the CSV of
# every draw and the figures into $OUT (envelope.md, envelope.csv, results.json).
set -euo pipefail
# shellcheck source=tools/montecarlo/slurm/example.conf
source "$QRECOVER_CAMPAIGN"
shards=()
for ((k = 0; k < SHARDS; k++)); do
  shards+=("$OUT/shard-$k-of-$SHARDS.shard")
done
"$MONTECARLO" --merge "${shards[@]}" --markdown "$OUT/envelope.md" --csv "$OUT/envelope.csv" \
  --file "$OUT/results.json"
