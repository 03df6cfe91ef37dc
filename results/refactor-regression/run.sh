#!/bin/bash
# usage: run.sh BIN OUT  -- the regression scenes, for before/after comparison
set -u
BIN=$(realpath "$1"); OUT=$(realpath -m "$2"); SRC=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p $OUT/prm
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
cp "$(dirname "$0")/mu_i.prm" $OUT/prm/
for f in continuum/scenes/default.prm continuum/scenes/default_q3.prm continuum/scenes/system_a.prm continuum/scenes/system_c.prm; do
  cp $SRC/$f $OUT/prm/
done
for f in tests/prm/dem_short.prm tests/prm/dem_walls_short.prm tests/prm/dem_cylinder_tiny.prm; do
  cp $SRC/$f $OUT/prm/
done
cd $OUT
for n in default default_q3 system_a system_c mu_i; do
  printf 'subsection Output\n  set Directory = out/%s\nend\n' $n >> prm/$n.prm
  sed -i "s@set Table = results/@set Table = $SRC/results/@" prm/$n.prm; $BIN run prm/$n.prm > $n.log 2>&1; echo "$n rc=$?"
done
cp prm/default.prm prm/default_mpi.prm; printf 'subsection Output\n  set Directory = out/default_mpi\nend\n' >> prm/default_mpi.prm
mpirun --oversubscribe -np 2 $BIN run prm/default_mpi.prm > default_mpi.log 2>&1; echo "mpi rc=$?"
for n in dem_short dem_walls_short dem_cylinder_tiny; do
  printf 'subsection Output\n  set Directory = out/%s\nend\n' $n >> prm/$n.prm
  ( cd prm && $BIN dem $n.prm > ../$n.log 2>&1; echo "$n rc=$?" )
done
