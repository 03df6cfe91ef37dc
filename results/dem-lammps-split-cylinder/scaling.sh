#!/bin/sh
# particle-steps/s of the R = 40 r_min cylinder's compression (10000
# steps): native on 1 and 2 threads, LAMMPS on 1 and 2 processes, one
# after the other on this machine. Usage: scaling.sh SHEARZONE OUTDIR
set -u
B=$1
O=$2
S=$(dirname "$0")/scaling_R40.prm
mkdir -p "$O"
# native: the wall time of 10000 steps less that of 100 (the set-up:
# placement, first snapshot)
timed() {
  start=$(date +%s.%N)
  "$B" dem "$S" --set Run/Threads=$1 --set "Run/End time=$2" --set Output/Directory="$O/native$1" > "$O/native$1.log" 2>&1
  end=$(date +%s.%N)
  rm -rf "$O/native$1" "$O/native$1.partial"
  echo "$end - $start" | bc
}
for t in 1 2; do
  short=$(timed $t 1.4e-4)
  long=$(timed $t 0.015)
  echo "native $t threads: 10000 steps in $long s, 100 in $short s"
done
for p in 1 2; do
  rm -rf "$O/lammps$p" "$O/lammps$p.partial"
  "$B" dem "$S" --set Run/Engine=lammps --set Run/Processes=$p --set Output/Directory="$O/lammps$p" > "$O/lammps$p.log" 2>&1
  grep "Loop time" "$O/lammps$p.partial/lammps/log.lammps"
done
