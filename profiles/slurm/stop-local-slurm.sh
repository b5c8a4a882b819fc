#!/usr/bin/env bash
# Stop the single-node Slurm started by local-slurm.sh (slurmd, slurmctld, then munged).
# Packages and /etc/slurm/slurm.conf stay; local-slurm.sh starts it again. Safe to run twice.
set -euo pipefail

[ "$(id -u)" -eq 0 ] || { echo "stop-local-slurm: error: run as root" >&2; exit 1; }
if [ -e /etc/slurm/slurm.conf ] && ! grep -q "auvpaper profiles/slurm/local-slurm.sh" /etc/slurm/slurm.conf; then
    echo "stop-local-slurm: error: /etc/slurm/slurm.conf was not written by local-slurm.sh" >&2
    exit 1
fi

stop() {  # pidfile program
    local pid
    if [ -s "$1" ] && pid=$(cat "$1") && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$2" ]; then
        echo "stop-local-slurm: stopping $2 ($pid)"
        kill "$pid"
        for _ in $(seq 40); do [ -e "/proc/$pid" ] || return 0; sleep 0.25; done
        echo "stop-local-slurm: error: $2 ($pid) did not stop" >&2
        return 1
    fi
}
stop /run/slurmd.pid slurmd
stop /run/slurmctld.pid slurmctld
if [ -x /etc/init.d/munge ]; then
    /etc/init.d/munge stop >/dev/null || true
fi
echo "stop-local-slurm: stopped"
