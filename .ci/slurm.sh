#!/usr/bin/env bash
# A one-node Slurm cluster on this machine (Debian's slurm-wlm and munge, localhost only),
# then the shipped job-array sweep (examples/slurm/submit.sh) on it: its merged result must be
# byte for byte the single-process sweep's. Installs what it needs; run as root by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v slurmctld > /dev/null 2>&1; then
  echo "== installing slurm-wlm and munge"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge > /dev/null
fi
host=$(hostname -s)
cpus=$(nproc)
# The daemons find each other by the host's name: make sure it resolves (to loopback).
getent hosts "$host" > /dev/null || echo "127.0.0.1 $host" >> /etc/hosts
work=$(mktemp -d /tmp/auv-slurm.XXXXXX)
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/munge /etc/munge
# munge: a key and the daemon.
if [ ! -s /etc/munge/munge.key ]; then
  dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
fi
chown -R munge:munge /etc/munge /run/munge 2>/dev/null || true
chmod 400 /etc/munge/munge.key
pgrep -x munged > /dev/null || su -s /bin/sh munge -c "/usr/sbin/munged" 2>/dev/null || /usr/sbin/munged --force
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=auv-ci
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
MpiDefault=none
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
# Plain process tracking: no cgroups are needed (nor, in a container, available).
printf "CgroupPlugin=cgroup/v1\nCgroupAutomount=no\nConstrainCores=no\nConstrainRAMSpace=no\n" > /etc/slurm/cgroup.conf
pkill -x slurmctld 2>/dev/null || true
pkill -x slurmd 2>/dev/null || true
sleep 1
/usr/sbin/slurmctld -i
/usr/sbin/slurmd
for _ in $(seq 60); do
  if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|alloc)'; then break; fi
  sleep 1
done
sinfo
bin=$(pwd)/target/release/auv-energy
scenario=$(pwd)/examples/ensemble-tidal.toml
flags="--launch-window 0,21600,21600 --hotel-w 15,25"
echo "== sweep as a job array of 3 shards"
SCENARIO=$scenario OUT=$work/array SHARDS=3 SWEEP_FLAGS=$flags AUV_ENERGY=$bin WAIT=1 \
  examples/slurm/submit.sh
echo "== the same sweep in one process"
# shellcheck disable=SC2086
"$bin" sweep "$scenario" $flags --out "$work/single" > /dev/null
for f in sweep.csv summary.csv summary.json; do
  cmp "$work/array/merged/$f" "$work/single/$f"
done
echo "job-array sweep merged = single process ($(($(wc -l < "$work/single/sweep.csv") - 1)) plans)"
pkill -x slurmd || true
pkill -x slurmctld || true
