#!/usr/bin/env bash
# Sharded drillstab run on one machine with GNU parallel (docs/sharding.md).
#
# Usage:
#   examples/sharding/gnu_parallel.sh N OUT -- COMMAND ARGS...
# e.g.
#   examples/sharding/gnu_parallel.sh 4 results/study -- \
#       study --vary rock.intrinsic_specific_energy="40 MPa,60 MPa,80 MPa" --points 31
#
# Runs `drillstab COMMAND ARGS... --shard i/N --out OUT.shards/i --resume` for i = 1..N,
# JOBS at a time (default: the number of cores), each shard on RAYON_NUM_THREADS threads
# (default 1, so JOBS shards fill JOBS cores), then
# `drillstab merge OUT OUT.shards/1 ... OUT.shards/N`, which writes into OUT exactly the
# files `drillstab COMMAND ARGS... --out OUT` writes. Running the script again after an
# interruption continues the unfinished shards (--resume) and merges.
#
# Environment: DRILLSTAB (the binary; default: drillstab on PATH), JOBS, RAYON_NUM_THREADS.
# Needs GNU parallel (Debian/Ubuntu: apt-get install parallel).
set -euo pipefail

usage() {
    sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2
    exit 2
}
[ $# -ge 4 ] && [ "$3" = "--" ] || usage
shards=$1
out=$2
shift 3
case $shards in
    '' | *[!0-9]*) echo "error: N = $shards is not a whole number" >&2; exit 2 ;;
esac
command -v parallel >/dev/null || {
    echo "error: GNU parallel not found (Debian/Ubuntu: apt-get install parallel)" >&2
    exit 2
}
drillstab=${DRILLSTAB:-drillstab}
jobs=${JOBS:-$(nproc 2>/dev/null || echo 1)}
export RAYON_NUM_THREADS=${RAYON_NUM_THREADS:-1}

mkdir -p "$out.shards"
# -q keeps every argument as one word (values with spaces, e.g. "40 MPa,60 MPa");
# --halt now,fail=1 stops the other shards when one fails (their rows are kept)
parallel -q --will-cite --jobs "$jobs" --halt now,fail=1 \
    "$drillstab" --quiet "$@" --shard "{}/$shards" --out "$out.shards/{}" --resume \
    ::: $(seq 1 "$shards")
dirs=()
for i in $(seq 1 "$shards"); do
    dirs+=("$out.shards/$i")
done
"$drillstab" merge "$out" "${dirs[@]}"
