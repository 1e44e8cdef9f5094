#!/usr/bin/env bash
# Sharded drillstab run on a SLURM cluster: one job-array task per shard, then the merge as
# a job that depends on the whole array (docs/sharding.md).
#
# Usage (on a login node, in a directory every node sees):
#   bash examples/sharding/slurm_array.sbatch N OUT -- COMMAND ARGS...
# e.g.
#   bash examples/sharding/slurm_array.sbatch 16 results/study -- \
#       study --vary rock.intrinsic_specific_energy="40 MPa,60 MPa,80 MPa" --points 101
#
# This submits `sbatch --array=1-N` of this file (task i runs
# `drillstab COMMAND ARGS... --shard i/N --out OUT.shards/i --resume`), then the merge
# `drillstab merge OUT OUT.shards/1 ... OUT.shards/N` with --dependency=afterok on the array,
# and prints both job ids. If a task fails, the merge is cancelled: resubmit the same
# command line (finished shards are kept, unfinished ones continue), or merge by hand:
#   drillstab merge OUT OUT.shards/*
#
# Environment: DRILLSTAB (the binary; default: drillstab on PATH of the compute nodes),
# SBATCH_OPTIONS (extra sbatch options for both jobs, e.g. "--partition=short --time=1:00:00"),
# DRILLSTAB_SLURM_WAIT=1 (wait until the merge has finished; used by the tests).
# Each task gets --cpus-per-task=1 (RAYON_NUM_THREADS follows SLURM_CPUS_PER_TASK).
#SBATCH --job-name=drillstab-shard
#SBATCH --cpus-per-task=1
#SBATCH --output=drillstab-shard-%A_%a.log
set -euo pipefail

[ $# -ge 4 ] && [ "$3" = "--" ] || {
    sed -n '2,/^#SBATCH/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2
    exit 2
}
shards=$1
out=$2
drillstab=${DRILLSTAB:-drillstab}

case ${DRILLSTAB_SHARD_STEP:-submit} in
    submit)
        case $shards in
            '' | *[!0-9]*) echo "error: N = $shards is not a whole number" >&2; exit 2 ;;
        esac
        mkdir -p "$out.shards"
        # shellcheck disable=SC2086 # SBATCH_OPTIONS is a list of options
        array=$(DRILLSTAB_SHARD_STEP=shard sbatch --parsable --export=ALL \
            --array="1-$shards" ${SBATCH_OPTIONS:-} "$0" "$@")
        array=${array%%;*}
        wait=()
        [ "${DRILLSTAB_SLURM_WAIT:-0}" = 1 ] && wait=(--wait)
        # shellcheck disable=SC2086
        merge=$(DRILLSTAB_SHARD_STEP=merge sbatch --parsable --export=ALL \
            --job-name=drillstab-merge --output="drillstab-merge-%j.log" \
            --dependency="afterok:$array" --kill-on-invalid-dep=yes "${wait[@]}" ${SBATCH_OPTIONS:-} "$0" "$@")
        merge=${merge%%;*}
        echo "submitted shards: job array $array (1-$shards); merge: job $merge into $out"
        if [ ${#wait[@]} -gt 0 ]; then
            # sbatch --wait returns 0 for a job cancelled before it started (a failed shard)
            state=$(scontrol show job "$merge" 2>/dev/null | grep -o 'JobState=[A-Z_]*' || true)
            if [ "$state" != JobState=COMPLETED ]; then
                echo "error: merge job $merge did not complete (${state:-state unknown}); see drillstab-shard-${array}_*.log" >&2
                exit 1
            fi
        fi
        ;;
    shard)
        shift 3
        export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
        "$drillstab" --quiet "$@" --shard "$SLURM_ARRAY_TASK_ID/$shards" \
            --out "$out.shards/$SLURM_ARRAY_TASK_ID" --resume
        ;;
    merge)
        dirs=()
        for i in $(seq 1 "$shards"); do
            dirs+=("$out.shards/$i")
        done
        "$drillstab" merge "$out" "${dirs[@]}"
        ;;
esac
