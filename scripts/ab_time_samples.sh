#!/bin/bash
# Wall-time A/B of two builds on a shared machine (a development aid).
#
# usage: scripts/ab_time_samples.sh A B [ROUNDS]
#   A, B: binaries of `examples/time_samples` from the two builds, e.g.
#         cargo build --release --example time_samples && cp target/release/examples/time_samples /tmp/ts_a
# Alternates them ROUNDS times (default 10), 500 trajectories each, and prints for each the smallest
# "whole run" and "typical sample" µs of its rounds: the least disturbed rounds, which reproduce
# differences of about 1 % where single runs swing by 10 %.
set -eu
a=$1; b=$2; n=${3:-10}
for _ in $(seq "$n"); do
  echo "A $("$a" 500 | tail -1)"
  echo "B $("$b" 500 | tail -1)"
done | awk '{w = $4; t = $10; k = $1
  if (!(k in W) || w < W[k]) W[k] = w
  if (!(k in T) || t < T[k]) T[k] = t}
  END {for (k in W) print k, "whole", W[k], "µs a sample, typical sample", T[k], "µs"}' | sort
