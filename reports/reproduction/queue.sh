#!/bin/bash
# A campaign's runs, one at a time per worker, each with its own stage overlay: start one
# worker per core; each takes the first line of QUEUE (under a lock) until none is left.
#     bash reports/reproduction/queue.sh QUEUE > w1.log 2>&1 &      # and again for the second core
# A line is "DIR CONFIG... RUN" (RUN: start/phiX_FY_seedZ, its file under DIR/results/runs;
# the last CONFIGs are the stage's overlays), or "CMD DIR COMMAND..." for any shell command
# run in DIR. Lines may be added to QUEUE while the workers run. SIGTERM to a run's engine
# (pkill -TERM -f "engine run --phi 0.624") saves its state; the same line goes on from there.
queue=${1:?usage: queue.sh QUEUE}
while true; do
  line=$(flock "$queue.lock" bash -c "head -1 '$queue'; sed -i 1d '$queue'")
  [ -z "$line" ] && break
  echo "$(date +%T) start: $line"
  set -- $line
  if [ "$1" = CMD ]; then
    dir=$2; shift 2
    (cd "$dir" && NUMBA_CACHE_DIR="$dir/.numba" bash -c "$*")
  else
    dir=$1; shift
    run=${@: -1}
    configs=${@:1:$#-1}
    (cd "$dir" && NUMBA_CACHE_DIR="$dir/.numba" snakemake "results/runs/$run.nc" --configfile $configs --cores 1 --nolock -q)
  fi
  rc=$?      # before $(date) below, which would set $? to its own
  echo "$(date +%T) done ($rc): $line"
done
