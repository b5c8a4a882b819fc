#!/usr/bin/env bash
# Bring up a single-node Slurm on this Debian machine (as root), to try the cluster profile:
#   sudo bash profiles/slurm/local-slurm.sh        # then: sinfo; stop: profiles/slurm/stop-local-slurm.sh
# Installs slurm-wlm and munge from Debian's packages, writes /etc/slurm/slurm.conf for this host
# alone (its real CPUs and memory from `slurmd -C`, no accounting daemon: squeue and a job
# completion log instead of sacct), starts munged, slurmctld and slurmd, and waits until a job
# runs. Safe to run again: it installs, writes and starts only what is missing or changed, and it
# never overwrites a slurm.conf that it did not write.
set -euo pipefail

CONF=/etc/slurm/slurm.conf
MARK="# Written by auvpaper profiles/slurm/local-slurm.sh (single-node test cluster)."
CTLD_PID=/run/slurmctld.pid
SLURMD_PID=/run/slurmd.pid
LOGDIR=/var/log/slurm
STATEDIR=/var/lib/slurm

say() { echo "local-slurm: $*"; }
die() { echo "local-slurm: error: $*" >&2; exit 1; }

[ "$(id -u)" -eq 0 ] || die "run as root (it installs packages and starts daemons)"
command -v apt-get >/dev/null || die "needs a Debian-like system with apt-get"

# 1. packages
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    say "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq slurm-wlm munge >/dev/null
fi

# 2. munge (authentication between the Slurm daemons and commands)
if [ ! -s /etc/munge/munge.key ]; then
    say "creating the munge key"
    mungekey --create --keyfile=/etc/munge/munge.key
fi
chown munge:munge /etc/munge/munge.key && chmod 0400 /etc/munge/munge.key
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    say "starting munged"
    /etc/init.d/munge start >/dev/null
    for _ in $(seq 20); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.5; done
    munge -n | unmunge >/dev/null || die "munged does not answer"
fi

# 3. slurm.conf for this host
host=$(hostname -s)
node=$(slurmd -C | head -n 1)            # NodeName=... CPUs=... RealMemory=... as slurmd sees it
cpus=$(sed -n 's/.*CPUs=\([0-9]*\).*/\1/p' <<<"$node")
sockets=$(sed -n 's/.*SocketsPerBoard=\([0-9]*\).*/\1/p' <<<"$node")
cores=$(sed -n 's/.*CoresPerSocket=\([0-9]*\).*/\1/p' <<<"$node")
threads=$(sed -n 's/.*ThreadsPerCore=\([0-9]*\).*/\1/p' <<<"$node")
memory=$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<<"$node")
[ -n "$cpus" ] && [ -n "$memory" ] || die "cannot read this node's CPUs and memory from 'slurmd -C': $node"

new=$(mktemp)
trap 'rm -f "$new"' EXIT
cat >"$new" <<CONFEOF
$MARK
ClusterName=auvpaper-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=slurm
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
ReturnToService=2
SlurmctldPidFile=$CTLD_PID
SlurmdPidFile=$SLURMD_PID
SlurmdSpoolDir=$STATEDIR/slurmd
StateSaveLocation=$STATEDIR/slurmctld
SlurmctldLogFile=$LOGDIR/slurmctld.log
SlurmdLogFile=$LOGDIR/slurmd.log
SchedulerType=sched/backfill
# cores and memory are both consumable: jobs run side by side as far as their requests fit
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=1000
# no slurmdbd: sacct has nothing to read; finished jobs stay in squeue for 1 h (the
# Snakemake plugin's squeue status check needs at least 2) and are recorded in the jobcomp log
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/filetxt
JobCompLoc=$LOGDIR/jobcomp.log
MinJobAge=3600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus SocketsPerBoard=${sockets:-1} CoresPerSocket=${cores:-$cpus} ThreadsPerCore=${threads:-1} RealMemory=$memory State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONFEOF

changed=0
if [ -e "$CONF" ] && ! grep -qxF "$MARK" "$CONF"; then
    die "$CONF exists and was not written by this script; not touching it"
fi
if ! cmp -s "$new" "$CONF" 2>/dev/null; then
    say "writing $CONF ($cpus CPUs, $memory MB)"
    install -m 0644 "$new" "$CONF"
    changed=1
fi
install -d -o slurm -g slurm "$STATEDIR/slurmctld" "$LOGDIR"
install -d "$STATEDIR/slurmd"

# 4. daemons
alive() { [ -s "$1" ] && [ "$(cat "/proc/$(cat "$1")/comm" 2>/dev/null)" = "$2" ]; }
stop_daemon() {  # pidfile name
    if alive "$1" "$2"; then
        kill "$(cat "$1")"
        for _ in $(seq 40); do alive "$1" "$2" || break; sleep 0.25; done
    fi
}
if [ "$changed" = 1 ]; then
    stop_daemon "$SLURMD_PID" slurmd
    stop_daemon "$CTLD_PID" slurmctld
fi
if ! alive "$CTLD_PID" slurmctld; then
    say "starting slurmctld"
    slurmctld
fi
if ! alive "$SLURMD_PID" slurmd; then
    say "starting slurmd"
    slurmd
fi

# 5. wait for the node, then run one job
for _ in $(seq 60); do
    state=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
    case "$state" in
        idle|mix|alloc) break ;;
        down*|drain*|drng*) scontrol update NodeName="$host" State=RESUME 2>/dev/null || true ;;
    esac
    sleep 0.5
done
case "$state" in
    idle|mix|alloc) ;;
    *) die "node $host is '${state:-not known}' (see $LOGDIR/slurmctld.log and $LOGDIR/slurmd.log)" ;;
esac
timeout 60 srun --quiet --job-name=local-slurm-check true || die "a test job (srun true) did not run"
say "ready: partition debug, node $host ($cpus CPUs, $memory MB); try: sinfo"
