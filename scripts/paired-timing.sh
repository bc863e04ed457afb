#!/bin/bash
# Paired timing of two builds of `examples/profile_stage3` (BENCHMARKS.md: the Stage 3 run).
#
# The VM's speed drifts by ±20 % within minutes; running both binaries at the same time, one on
# each core (swapped every round), and taking the ratio of their times cancels most of it.
#
#   cargo build --release -p chauffeur --example profile_stage3 && cp target/release/examples/profile_stage3 /tmp/b
#   (the same for the other commit into /tmp/a)
#   scripts/paired-timing.sh 12 /tmp/a /tmp/b
set -euo pipefail
reps=$1; a=$2; b=$3
out=$(mktemp -d)
for i in $(seq "$reps"); do
  if [ $((i % 2)) -eq 0 ]; then ca=0; cb=1; else ca=1; cb=0; fi
  NODES=101 RUNS=${RUNS:-40} taskset -c $ca "$a" > "$out/a" &
  NODES=101 RUNS=${RUNS:-40} taskset -c $cb "$b" > "$out/b" &
  wait
  echo "$(head -1 "$out/a" | awk '{print $5}') $(head -1 "$out/b" | awk '{print $5}')"
done | python3 -c "
import sys, statistics
a, b = zip(*(map(float, l.split()) for l in sys.stdin))
r = [y / x for x, y in zip(a, b)]
print('A median %.2f ms | B median %.2f ms | B/A median %.3f (range %.3f..%.3f)'
      % (statistics.median(a), statistics.median(b), statistics.median(r), min(r), max(r)))
"
rm -r "$out"
