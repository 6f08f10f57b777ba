#!/bin/bash
# The slope_sigma runs of ../../README.md ("The slope under the robot"),
# from the repository root:
#   bash bench/reports/2026-12-17-defaults/json/slope/run.sh OUT 2d "1 2" "0 0.04" bench/routes/house_*.csv
# (OUT SENSORS "SEEDS" "SIGMAS" ROUTES...); two runs at a time.
out=$1; sensors=$2; seeds=$3; sigmas=$4; shift 4
mkdir -p "$out"
incline=${INCLINE:-build/bindings/incline}
world=${WORLD:-../shared/data/worlds/simple_uneven_house.dae}
for r in "$@"; do for seed in $seeds; do for s in $sigmas; do
  f=$out/$(basename "$r" .csv)_${sensors}_seed${seed}_sig$s.json
  [ -f "$f" ] && continue
  echo "$incline evaluate --world $world --map auto --route $r --sensors $sensors --seed $seed --quiet --json $f --set slope_sigma=$s > $f.log 2>&1"
done; done; done | xargs -P 2 -I{} bash -c "{}"
