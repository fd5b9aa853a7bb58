#!/bin/sh
# Side-by-side: folla's RRTx, OMPL RRT* and OMPL RRTXstatic on world_blocks.txt, seeds 1-5.
set -e
cd "$(dirname "$0")"
make -s ompl_bench
out=$(cargo bench -q -p folla_planner --no-default-features --bench compare 2>/dev/null)
echo "$out"
opt=$(echo "$out" | sed -n 's/^optimum (visibility graph): \([0-9.]*\) m/\1/p')
for planner in rrtstar rrtx; do
    for seed in 1 2 3 4 5; do
        ./ompl_bench world_blocks.txt "$planner" "$seed" "$opt" | sed 's/^/ompl /'
    done
done
