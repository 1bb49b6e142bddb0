#!/usr/bin/env bash
# `sheen farm` on a real Slurm cluster: one node on localhost, started here
# and stopped again on the way out.
#
# Installs Debian's slurm-wlm and munge when they are missing (as root, or
# through sudo; skipped with a message when neither can), writes a munge key
# and a slurm.conf into a temporary directory, starts munged, slurmctld and
# slurmd (no systemd), then submits the bench `spheres` scene with
# `sheen farm submit`:
#   1. as 16 tiles (--tiles 4x4) and a stitch: the stitched frame must be
#      byte for byte `sheen render` of the whole;
#   2. as a 10-frame sequence (one task a frame), one task of which is
#      killed mid-render and requeued (`scontrol requeue`: what Slurm does
#      to a task whose node fails, as the job's --requeue allows): every
#      frame must still be byte for byte the whole render's;
#   3. as 4 tiles whose output directory appears only after their first
#      attempts failed: the tasks requeue themselves and the stitched frame
#      is still byte for byte the whole render's;
#   4. as 4 tiles one of which fails on every attempt: its log and `sheen
#      farm status` say which tile failed for good, and nothing is stitched.
# It also checks that no task compiled a shader (the farm's shared cache is
# as `submit` left it).
# It also prints the wall times on the cluster (16 tiles and a stitch
# against one task rendering the whole frame) for the README.
#
# usage: scripts/slurm_test.sh [SHEEN]   (default: target/release/sheen)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
SHEEN=$(realpath "${1:-target/release/sheen}")

say() { echo "slurm_test: $*"; }

# --- Slurm and munge, installed only when missing ---------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    if [ "$(id -u)" = 0 ]; then
        as_root=()
    elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
        as_root=(sudo -n)
    else
        say "SKIPPED: Slurm is not installed and this user cannot install it (not root, no sudo)"
        exit 0
    fi
    say "installing slurm-wlm and munge (Debian packages)"
    export DEBIAN_FRONTEND=noninteractive
    if ! "${as_root[@]}" apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null 2>&1; then
        "${as_root[@]}" apt-get update >/dev/null 2>&1 || true
        if ! "${as_root[@]}" apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null; then
            say "SKIPPED: apt-get could not install slurm-wlm and munge"
            exit 0
        fi
    fi
fi
if [ "$(id -u)" != 0 ]; then
    # slurmd must run as root to start jobs as their users.
    say "SKIPPED: slurmd needs root to run jobs (this is user $(id -un))"
    exit 0
fi

# --- A one-node cluster in a temporary directory ----------------------------
T=$(mktemp -d /tmp/sheen-slurm.XXXXXX)
chmod 755 "$T"
PIDS=()
cleanup() {
    local pid
    for pid in "${PIDS[@]}"; do
        kill "$pid" 2>/dev/null || true
    done
    for pid in "${PIDS[@]}"; do
        for _ in $(seq 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        kill -9 "$pid" 2>/dev/null || true
    done
    if [ "${KEEP:-}" = "" ]; then rm -rf "$T"; else echo "slurm_test: kept $T"; fi
}
trap cleanup EXIT

mkdir -p "$T/munge" "$T/state" "$T/spool" "$T/log" "$T/job"
chmod 700 "$T/munge"
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge/munge.key"
SOCKET=$T/munge/munge.socket
munged -F --force --key-file="$T/munge/munge.key" --socket="$SOCKET" --pid-file="$T/munge/munged.pid" \
    --log-file="$T/log/munged.log" --seed-file="$T/munge/munged.seed" >"$T/log/munged.out" 2>&1 &
PIDS+=($!)

HOST=$(uname -n | cut -d. -f1)
CPUS=$(nproc)
MEM=$(awk '/MemTotal/ { print int($2 / 1024 / 2) }' /proc/meminfo)
PORT=$((20000 + RANDOM % 20000))
export SLURM_CONF=$T/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=sheentest
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCKET,cred_expire=5
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool/%n
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
SlurmdTimeout=30
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=local Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF

for _ in $(seq 50); do [ -S "$SOCKET" ] && break; sleep 0.1; done
[ -S "$SOCKET" ] || { say "FAILED: munged did not start"; cat "$T/log/munged.log" || true; exit 1; }
slurmctld -D -f "$SLURM_CONF" >"$T/log/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" >"$T/log/slurmd.out" 2>&1 &
PIDS+=($!)

up=""
for _ in $(seq 100); do
    if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then up=1; break; fi
    sleep 0.2
done
if [ -z "$up" ]; then
    say "FAILED: the node did not come up"
    tail -20 "$T/log/slurmctld.log" "$T/log/slurmd.log" 2>/dev/null || true
    exit 1
fi
say "cluster up: node $HOST, $CPUS CPUs, slurmctld on port $PORT"

# Waits until none of the given job ids is in the queue (at most $2 s).
wait_jobs() {
    local ids=$1 limit=$2 i
    for i in $(seq $((limit * 5))); do
        [ -z "$(squeue -h -j "$ids" -o %i 2>/dev/null)" ] && return 0
        sleep 0.2
    done
    say "FAILED: jobs $ids still queued after ${limit}s"
    squeue -j "$ids" || true
    return 1
}

# --- The scene ---------------------------------------------------------------
cd "$T/job"
python3 "$ROOT/bench/make_scenes.py" "$T/job/bench" >/dev/null
cp bench/spheres.rib spheres.rib
"$SHEEN" render -q spheres.rib
mv spheres.tif whole.tif

# A 10-frame sequence: the camera moves, each frame names its image.
python3 - <<'EOF'
lines = open("spheres.rib").read().splitlines()
head = [l for l in lines if l.startswith("Option")]
body = [l for l in lines if not l.startswith("Option")]
out = head[:]
for n in range(1, 11):
    out.append(f"FrameBegin {n}")
    for l in body:
        if l.startswith("Display"):
            l = f'Display "seq.{n:02d}.tif" "file" "rgba"'
        elif l == "Translate 0 0 16":
            l = f"Translate {0.15 * (n - 5):.2f} 0 16"
        elif l.startswith("PixelSamples") and n == 6:
            # Frame 6 is the one killed mid-render: a few seconds of
            # sampling, so that the kill lands while it renders however
            # fast the machine is.
            l = "PixelSamples 16 16"
        out.append(l)
    out.append("FrameEnd")
open("seq.rib", "w").write("\n".join(out) + "\n")
EOF
"$SHEEN" render -q seq.rib
mkdir -p whole_seq && mv seq.*.tif whole_seq/

# --- 1. 16 tiles and a stitch ------------------------------------------------
start=$(date +%s.%N)
out=$("$SHEEN" farm submit spheres.rib --tiles 4x4 --dir tiles.farm)
echo "$out"
render_id=$(echo "$out" | sed -n 's/^submitted job \([0-9]*\):.*/\1/p')
stitch_id=$(echo "$out" | sed -n 's/.*then stitch job \([0-9]*\).*/\1/p')
[ -n "$render_id" ] && [ -n "$stitch_id" ] || { say "FAILED: no job ids in: $out"; exit 1; }
cache_before=$(ls -l --time-style=+%s.%N tiles.farm/shaders)
[ -n "$(ls tiles.farm/shaders)" ] || { say "FAILED: submit compiled nothing into the farm's shader cache"; exit 1; }
wait_jobs "$render_id,$stitch_id" 300
tiles_wall=$(awk "BEGIN { printf \"%.1f\", $(date +%s.%N) - $start }")
"$SHEEN" farm status tiles.farm
if ! cmp -s spheres.tif whole.tif; then
    say "FAILED: the stitched frame differs from the whole render"
    ls -l tiles.farm/logs tiles.farm/state; tail -n 5 tiles.farm/logs/* || true
    exit 1
fi
if [ "$(ls -l --time-style=+%s.%N tiles.farm/shaders)" != "$cache_before" ]; then
    say "FAILED: a task compiled a shader instead of taking it from the farm's cache"
    exit 1
fi
say "16 tiles stitched: byte for byte the whole render (${tiles_wall}s on the cluster); no task compiled a shader"

# One task rendering the whole frame, for comparison.
mv spheres.tif stitched.tif
start=$(date +%s.%N)
out=$("$SHEEN" farm submit spheres.rib --dir whole.farm --cores "$CPUS")
id=$(echo "$out" | sed -n 's/^submitted job \([0-9]*\):.*/\1/p')
wait_jobs "$id" 300
whole_wall=$(awk "BEGIN { printf \"%.1f\", $(date +%s.%N) - $start }")
cmp -s spheres.tif whole.tif || { say "FAILED: the one-task render differs from the whole render"; exit 1; }
say "one task of $CPUS cores: ${whole_wall}s on the cluster"

# --- 2. A 10-frame sequence, one task killed mid-render and requeued ----------
out=$("$SHEEN" farm submit seq.rib --dir seq.farm --cores 1)
echo "$out"
seq_id=$(echo "$out" | sed -n 's/^submitted job \([0-9]*\):.*/\1/p')
# Task 5 renders frame 6: catch it while it renders (its image not yet
# written) and have Slurm kill and requeue it.
killed=""
for _ in $(seq 600); do
    state=$(squeue -h -j "${seq_id}_5" -o %T 2>/dev/null || true)
    if [ "$state" = RUNNING ] && [ ! -e seq.06.tif ]; then
        sleep 0.3
        if [ ! -e seq.06.tif ]; then
            scontrol requeue "${seq_id}_5"
            # A requeued job waits out cred_expire (5 s in this slurm.conf,
            # 120 s by default) before it may start again; this one need not.
            for _ in $(seq 100); do
                [ "$(squeue -h -j "${seq_id}_5" -o %T 2>/dev/null)" = PENDING ] && break
                sleep 0.1
            done
            scontrol update JobId="${seq_id}_5" StartTime=now
            killed=1
            say "killed task 5 (frame 6) mid-render and requeued it"
            break
        fi
    fi
    sleep 0.1
done
[ -n "$killed" ] || { say "FAILED: never caught task 5 running"; exit 1; }
[ ! -e seq.06.tif ] || { say "FAILED: frame 6 was written before the kill"; exit 1; }
wait_jobs "$seq_id" 600
"$SHEEN" farm status seq.farm
for n in $(seq -w 1 10); do
    if ! cmp -s "seq.$n.tif" "whole_seq/seq.$n.tif"; then
        say "FAILED: frame $n differs from the whole render"
        exit 1
    fi
done
if ! scontrol show job "${seq_id}_5" | grep -q 'Restarts=[1-9]'; then
    say "FAILED: task 5 was not restarted"
    scontrol show job "${seq_id}_5" || true
    exit 1
fi
say "10 frames, one requeued mid-render: every frame byte for byte the whole render"

# --- 3. Tasks that fail and are retried ---------------------------------------
# The tiles' directory is not there when the tasks first run (an output
# location a node cannot write yet: a mount not up, a directory still to be
# made): their tiles cannot be written, each task fails and requeues itself
# (scontrol requeue, --retries 2 by default); once the directory is there
# the retries succeed and the stitched frame is still byte for byte the
# whole render's. Slurm starts a requeued task after its requeue delay
# (cred_expire=5 in this slurm.conf; 120 s by default).
sed 's/"spheres.tif"/"small.tif"/; s/^Format .*/Format 64 36 1/' spheres.rib >small.rib
sed 's/"small.tif"/"late\/small.tif"/' small.rib >late.rib
mkdir late
"$SHEEN" render -q late.rib
mv late/small.tif small_whole.tif
rmdir late
out=$("$SHEEN" farm submit late.rib --tiles 2x2 --dir late.farm)
late_id=$(echo "$out" | sed -n 's/^submitted job \([0-9]*\):.*/\1/p')
late_stitch=$(echo "$out" | sed -n 's/.*then stitch job \([0-9]*\).*/\1/p')
seen=""
for _ in $(seq 300); do
    if grep -qs "requeueing it" late.farm/logs/render-"${late_id}"_*.log; then seen=1; break; fi
    sleep 0.1
done
[ -n "$seen" ] || { say "FAILED: no task of the late job failed and requeued itself"; tail -n 5 late.farm/logs/* || true; exit 1; }
mkdir late
wait_jobs "$late_id,$late_stitch" 120
status=$("$SHEEN" farm status late.farm 2>&1 || true)
echo "$status"
cmp -s late/small.tif small_whole.tif || { say "FAILED: the frame stitched after retries differs from the whole render"; exit 1; }
retried=$(grep -l "requeueing it" late.farm/logs/render-"${late_id}"_*.log | wc -l)
grep -q "failed and was requeued (attempt 1 exit status 1); now done" <<<"$status" \
    || { say "FAILED: sheen farm status does not say which tasks were retried"; exit 1; }
say "$retried of 4 tasks failed once, were requeued and succeeded; the stitched frame is byte for byte the whole render"

# --- 4. A task that fails for good --------------------------------------------
# Tile 2's file cannot be written (a directory stands in its place): its
# task fails on every attempt (--retries 1: two attempts), then says which
# tile and frame failed for good; the stitch never runs.
mkdir small.tif.tile2of4.sheentile
out=$("$SHEEN" farm submit small.rib --tiles 2x2 --dir small.farm --retries 1)
fail_id=$(echo "$out" | sed -n 's/^submitted job \([0-9]*\):.*/\1/p')
fail_stitch=$(echo "$out" | sed -n 's/.*then stitch job \([0-9]*\).*/\1/p')
wait_jobs "$fail_id,$fail_stitch" 120
status=$("$SHEEN" farm status small.farm 2>&1 || true)
echo "$status"
log="small.farm/logs/render-${fail_id}_2.log"
expected="  task 2 (tile 2 of 2x2) failed for good with exit status 1 after 2 attempts; its log: $(realpath small.farm)/logs/render-${fail_id}_2.log"
if ! grep -qxF "$expected" <<<"$status"; then
    say "FAILED: status does not name the failed tile; expected: $expected"
    exit 1
fi
for line in "sheen farm: task 2 (tile 2 of 2x2) failed with exit status 1 on attempt 1; requeueing it" \
    "sheen farm: task 2 (tile 2 of 2x2) failed for good with exit status 1 after 2 attempt(s)"; do
    if ! grep -qF "$line" "$log"; then
        say "FAILED: the task's log does not say: $line"
        cat "$log"
        exit 1
    fi
done
[ ! -e small.tif ] || { say "FAILED: a frame was stitched from a partial set of tiles"; exit 1; }
say "a task that fails for good is retried, then named in its log and in sheen farm status; no frame is stitched"
say "PASSED (tiles ${tiles_wall}s, one task ${whole_wall}s of wall time on this one-node cluster)"
