#!/usr/bin/env bash
# Starts a one-node Slurm (munged, slurmctld, slurmd) for the tests, all state in DIR.
#   tests/slurm/start-slurm.sh DIR [CTLD_PORT] [SLURMD_PORT]
# Writes DIR/slurm.conf, DIR/munge.key and DIR/env.sh (source it: SLURM_CONF and the munge
# socket for sbatch/squeue/scontrol). Exits 0 once `sinfo` shows the node idle; exits 77 when
# slurmctld is not installed (the caller decides whether that is a skip). Must run as root
# (munged and slurmd run as root here, which a test machine allows).
# Stop with tests/slurm/stop-slurm.sh DIR.
set -euo pipefail
DIR="${1:?usage: start-slurm.sh DIR [CTLD_PORT] [SLURMD_PORT]}"
CTLD_PORT="${2:-16817}"
SLURMD_PORT="${3:-16818}"
if [ "$(id -u)" -ne 0 ]; then
  echo "start-slurm: must run as root (munged and slurmd of the test cluster run as root)" >&2
  exit 77
fi
for tool in slurmctld slurmd munged sbatch squeue; do
  if ! command -v "$tool" >/dev/null 2>&1 && [ ! -x "/usr/sbin/$tool" ]; then
    echo "start-slurm: $tool is not installed (Debian packages slurm-wlm and munge)" >&2
    exit 77
  fi
done
mkdir -p "$DIR"/{state,spool,log,munge}
DIR="$(cd "$DIR" && pwd)"
chmod 700 "$DIR/munge"
HOST="$(hostname -s)"

# munge: a fresh key and its own socket, so nothing of the machine's munge is used.
dd if=/dev/urandom of="$DIR/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$DIR/munge/munge.key"
SOCKET="$DIR/munge/munge.socket"
/usr/sbin/munged --force --key-file="$DIR/munge/munge.key" --socket="$SOCKET" \
  --pid-file="$DIR/munge/munged.pid" --log-file="$DIR/log/munged.log" \
  --seed-file="$DIR/munge/munge.seed"

cat >"$DIR/slurm.conf" <<CONF
ClusterName=lfdemtest
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SOCKET
CredType=cred/munge
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SchedulerParameters=bf_interval=5
MinJobAge=600
KillWait=10
SlurmctldTimeout=30
SlurmdTimeout=60
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF

cat >"$DIR/env.sh" <<ENV
export SLURM_CONF=$DIR/slurm.conf
ENV
export SLURM_CONF="$DIR/slurm.conf"
/usr/sbin/slurmctld -i -f "$SLURM_CONF"
/usr/sbin/slurmd -f "$SLURM_CONF"
for _ in $(seq 1 60); do
  if sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
    echo "start-slurm: node $HOST up, controller 127.0.0.1:$CTLD_PORT, state in $DIR"
    exit 0
  fi
  sleep 1
done
echo "start-slurm: the node did not come up; logs in $DIR/log" >&2
tail -n 20 "$DIR/log/slurmctld.log" "$DIR/log/slurmd.log" >&2 || true
exit 1
