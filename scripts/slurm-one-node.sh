#!/bin/bash
# A one-node Slurm on this machine, for the sweep's test and bench (docs/dem-twin.md, "Sweeps on a
# cluster"): munged, slurmctld and slurmd as root, everything under DIR, nothing in /etc touched.
#   scripts/slurm-one-node.sh start DIR   prints the slurm.conf path once the node takes jobs
#   scripts/slurm-one-node.sh stop DIR
# Clients find the cluster with SLURM_CONF=DIR/slurm.conf. Ports are picked free at start.
set -euo pipefail
cmd=${1:?start|stop}; dir=$(realpath -m "${2:?DIR}")
stop() {
  for daemon in slurmd slurmctld munged; do
    [ -s "$dir/$daemon.pid" ] && kill "$(cat "$dir/$daemon.pid")" 2>/dev/null || true
  done
  for daemon in slurmd slurmctld munged; do
    for _ in $(seq 50); do
      [ -s "$dir/$daemon.pid" ] && kill -0 "$(cat "$dir/$daemon.pid")" 2>/dev/null || break
      sleep 0.1
    done
    rm -f "$dir/$daemon.pid"
  done
}
if [ "$cmd" = stop ]; then stop; exit 0; fi
[ "$cmd" = start ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }
[ "$(id -u)" = 0 ] || { echo "$0: a one-node Slurm here needs root (slurmd runs jobs as their users)" >&2; exit 2; }
for bin in munged slurmctld slurmd sbatch sinfo; do
  command -v "$bin" >/dev/null || { echo "$0: no $bin (Debian: slurmctld slurmd slurm-client munge)" >&2; exit 2; }
done
mkdir -p "$dir"/{state,spool,munge}
chmod 700 "$dir/munge"
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
host=$(hostname -s)
cpus=$(nproc)
dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$dir/munge/munge.key"
munged --force --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
  --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munge/munge.seed" \
  < /dev/null > /dev/null 2>&1
cat > "$dir/slurm.conf" <<CONF
ClusterName=afsd-one-node
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=afsd Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$dir/slurm.conf"
# The daemons keep none of this script's descriptors: a caller that reads its output to the end
# (a test's pipe) would otherwise wait for them.
slurmctld -f "$SLURM_CONF" < /dev/null > /dev/null 2>&1
slurmd -f "$SLURM_CONF" < /dev/null > /dev/null 2>&1
for _ in $(seq 300); do
  state=$(sinfo -h -N -o %T 2>/dev/null || true)
  if [ "$state" = idle ]; then echo "$SLURM_CONF"; exit 0; fi
  sleep 0.1
done
echo "$0: the node did not become idle in 30 s (state '${state:-none}'); logs in $dir" >&2
tail -n 5 "$dir"/slurmctld.log "$dir"/slurmd.log >&2 || true
stop
exit 1
