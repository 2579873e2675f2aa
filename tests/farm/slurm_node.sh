#!/usr/bin/env bash
# A single-node Slurm for tests, started by hand without systemd (../shared/notes/slurm.md):
# munged, slurmctld and slurmd with every file in one temporary folder. Sourced by test_farm.sh:
#   slurm_start DIR     start the daemons; exports SLURM_CONF; returns 1 when they cannot start
#   slurm_stop          cancel every job, wait for the queue to drain, stop the daemons by pid
# slurm_stop is safe to call twice and when slurm_start failed half-way.

slurm_start() {
  local dir=$1
  SLURM_TEST_DIR=$dir
  mkdir -p "$dir"/{munge,state,spool,log}
  chmod 700 "$dir/munge"
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$dir/munge/munge.key"
  # setsid: `timeout` and ctest kill their process group, which must not take the daemons with
  # it before slurm_stop has drained the queue.
  setsid munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/munge/munged.log" \
    --seed-file="$dir/munge/munged.seed" </dev/null || return 1
  local cpus mem_mib
  cpus=$(nproc)
  mem_mib=$(awk '/MemTotal/ { printf "%d", $2 / 1024 }' /proc/meminfo)
  cat >"$dir/slurm.conf" <<CONF
ClusterName=svolodtest
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SlurmdParameters=config_overrides
MailProg=/bin/true
DependencyParameters=kill_invalid_depend
SchedulerParameters=batch_sched_delay=0
KillWait=2
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mib State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$dir/slurm.conf"
  setsid slurmctld -f "$SLURM_CONF" </dev/null || return 1
  setsid slurmd -f "$SLURM_CONF" -N localhost </dev/null || return 1
  local i
  for i in $(seq 1 100); do
    if sinfo -h -N -o '%T' 2>/dev/null | grep -qx idle; then return 0; fi
    sleep 0.2
  done
  echo "slurm_node: the node did not become idle; slurmd log:" >&2
  tail -5 "$dir/log/slurmd.log" >&2 || true
  return 1
}

slurm_stop() {
  local dir=${SLURM_TEST_DIR:-}
  [ -n "$dir" ] || return 0
  if [ -f "$dir/slurmctld.pid" ]; then
    scancel --full --signal=KILL --user=root >/dev/null 2>&1 || true
    local i
    for i in $(seq 1 50); do
      [ -z "$(squeue -h 2>/dev/null)" ] && break
      sleep 0.2
    done
  fi
  local pidfile
  for pidfile in "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munge/munged.pid"; do
    if [ -f "$pidfile" ]; then
      local pid
      pid=$(cat "$pidfile")
      kill "$pid" 2>/dev/null || true
      for i in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
  done
  SLURM_TEST_DIR=
}
