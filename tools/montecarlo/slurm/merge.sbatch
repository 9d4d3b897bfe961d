#!/usr/bin/env bash
# The campaign's merge (qrecover-campaign submits it after the shards): the tables, the CSV of
# every draw, the figures and the success map into $OUT (envelope.md, envelope.csv, results.json,
# envelope.png).
set -euo pipefail
# shellcheck source=tools/montecarlo/slurm/example.conf
source "$QRECOVER_CAMPAIGN"
shards=()
for ((k = 0; k < SHARDS; k++)); do
  shards+=("$OUT/shard-$k-of-$SHARDS.shard")
done
"$MONTECARLO" --merge "${shards[@]}" --markdown "$OUT/envelope.md" --csv "$OUT/envelope.csv" \
  --file "$OUT/results.json"
# The figure of success over speed x incidence, where matplotlib is (python3-matplotlib). Slurm
# runs a copy of this script: qrecover-campaign says where the plotter is.
if [ -n "${QRECOVER_ENVELOPE_PLOT:-}" ] && /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
  "$QRECOVER_ENVELOPE_PLOT" "$OUT/envelope.csv" "$OUT/envelope.png"
fi
