#!/bin/bash
# Side-by-side wall time of two idim binaries: alternating whole-process runs of
# `identify DATA --method all`, the median and minimum of each (the machine drifts
# from day to day, so a revision is only compared with another run beside it).
# usage: benches/paired_wall.sh BIN_A BIN_B [RUNS] [DATA]
A=$1; B=$2; N=${3:-30}; F=${4:-../shared/emps/DATA_EMPS.mat}
for i in $(seq $N); do
  for X in A B; do BIN=${!X}; s=$(date +%s%N); $BIN identify $F --method all >/dev/null 2>&1; e=$(date +%s%N); echo "$X $(( (e-s)/1000 ))"; done
done | sort -k1,1 -k2n | awk '{v[$1]=v[$1]" "$2; c[$1]++} END {for (k in v) {split(v[k],a," "); n=c[k]; printf "%s median %.1f ms (min %.1f)\n", k, a[int((n+1)/2)]/1000, a[1]/1000}}'
