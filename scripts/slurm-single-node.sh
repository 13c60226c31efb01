#!/usr/bin/env bash
# Start/stop a throwaway single-node Slurm cluster (Debian 12, Slurm 22.05, as root, no systemd).
#   scripts/slurm-single-node.sh up DIR    # prints `export SLURM_CONF=DIR/slurm.conf` on stdout
#   scripts/slurm-single-node.sh down DIR  # never fails if already down
# Usage from a caller:  eval "$(scripts/slurm-single-node.sh up /tmp/slurm)"
# Everything lives in DIR except munged and its key (/etc/munge, /run/munge), which need system paths.
# All diagnostics go to stderr so that stdout stays eval-able.
set -euo pipefail

die() { echo "slurm-single-node: $1" >&2; exit "${2:-1}"; }   # die MESSAGE [EXIT_CODE]
log() { echo "slurm-single-node: $*" >&2; }

[[ $# -eq 2 && ( $1 == up || $1 == down ) ]] || die "usage: $0 up|down DIR" 2
cmd=$1
[[ $cmd == down && ! -d $2 ]] && exit 0   # nothing was ever started there
mkdir -p "$2"
DIR=$(cd "$2" && pwd -P)   # absolute: the path goes into slurm.conf and SLURM_CONF
CONF=$DIR/slurm.conf

# Is pid $1 a live (not zombie: PID 1 here may reap late) process named $2? Pids get reused.
running() {
  local st
  st=$(sed -n 's/^[0-9]* (\(.*\)) \(.\).*/\1 \2/p' "/proc/$1/stat" 2>/dev/null || true)
  [[ -n $st && $st == "$2 "* && $st != *" Z" ]]
}
pid_of() { local pid; pid=$(cat "$DIR/$1.pid" 2>/dev/null || true); [[ $pid =~ ^[0-9]+$ ]] && running "$pid" "$1" && echo "$pid"; }

# Stop a daemon by its pid file and wait until it is gone.
stop_daemon() {
  local name=$1 pid i
  if pid=$(pid_of "$name"); then
    kill -TERM "$pid" 2>/dev/null || true
    i=0
    while running "$pid" "$name"; do      # 10 s for a clean shutdown, then SIGKILL
      ((++i == 100)) && { log "$name (pid $pid) ignored SIGTERM for 10 s; sending SIGKILL"; kill -KILL "$pid" 2>/dev/null || true; }
      sleep 0.1
    done
  fi
  rm -f "$DIR/$name.pid"
}

# SIGKILL pid $1 and, first, its descendants: a job's processes outlive a killed slurmstepd.
kill_tree() {
  local p
  kill -STOP "$1" 2>/dev/null || true     # no new children while we look
  for p in /proc/[0-9]*; do
    [[ $(sed -n 's/^.*) . \([0-9]*\) .*/\1/p' "$p/stat" 2>/dev/null) == "$1" ]] && kill_tree "${p#/proc/}"
  done
  kill -KILL "$1" 2>/dev/null || true
}

down() {
  local i p
  # Cancel jobs first: slurmstepd outlives slurmd, and a fresh cluster reuses job ids from 1.
  if pid_of slurmctld >/dev/null; then
    SLURM_CONF=$CONF scancel --partition=main >/dev/null 2>&1 || true
    for ((i = 0; i < 50; i++)); do
      [[ -z $(SLURM_CONF=$CONF squeue -h 2>/dev/null) ]] && break
      sleep 0.2
    done
  fi
  stop_daemon slurmd       # node daemon first, so the controller does not mark it DOWN mid-stop
  stop_daemon slurmctld
  # Stray step daemons of this cluster: slurmd passed our SLURM_CONF on to them.
  for p in /proc/[0-9]*; do
    running "${p#/proc/}" slurmstepd || continue
    grep -qzxF "SLURM_CONF=$CONF" "$p/environ" 2>/dev/null && kill_tree "${p#/proc/}"
  done
  return 0
}

[[ $cmd == up ]] || { down; exit 0; }

# ---- up ----
missing=()
for c in slurmctld slurmd sbatch squeue sinfo scontrol munged munge unmunge; do
  command -v "$c" >/dev/null 2>&1 || missing+=("$c")
done
((${#missing[@]} == 0)) || die "missing ${missing[*]}; install with: apt-get install -y --no-install-recommends slurm-wlm munge" 3
[[ $(id -u) -eq 0 ]] || die "must run as root (SlurmUser=root, munged key setup)"

down                                    # idempotent: stop a previous cluster from this DIR
# A fresh controller state each time: stale jobs/node states from an earlier run would
# otherwise be recovered (and job ids would not restart at 1).
rm -rf "$DIR/state" "$DIR/spool" "$DIR/log"
mkdir -p "$DIR/spool" "$DIR/state" "$DIR/log"

# munge: the Debian package creates the key; make one only if it is absent.
munge_ok() { munge -n 2>/dev/null | unmunge >/dev/null 2>&1; }
if ! munge_ok; then
  if [[ ! -f /etc/munge/munge.key ]]; then
    mkdir -p /etc/munge
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
    chown munge:munge /etc/munge/munge.key && chmod 400 /etc/munge/munge.key
  fi
  # munged runs as user munge and needs its socket/pid dir owned by it (no systemd to make it).
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  chown munge:munge /run/munge /var/log/munge /var/lib/munge
  su -s /bin/sh munge -c munged || die "munged failed to start (see /var/log/munge/munged.log)"
  for ((i = 0; i < 50; i++)); do munge_ok && break; sleep 0.1; done
  munge_ok || die "munged started but 'munge -n | unmunge' fails (see /var/log/munge/munged.log)"
fi

H=$(hostname -s) C=$(nproc)
M=$(awk '/^MemTotal:/ {m = int($2 / 1024) - 1024; print (m > 256 ? m : 256)}' /proc/meminfo)
# NodeAddr/SlurmctldHost(addr)=127.0.0.1: no dependence on the hostname resolving.
cat >"$CONF" <<EOF
ClusterName=local
SlurmctldHost=$H(127.0.0.1)
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmdSpoolDir=$DIR/spool
StateSaveLocation=$DIR/state
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmUser=root
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
# kill_invalid_depend (DependencyParameters, not SchedulerParameters, in 22.05): cancel an afterok job
# whose dependency failed instead of leaving it pending forever (a squeue poll would hang).
# batch_sched_delay=0: array of 4 + dependent job in ~3 s instead of ~7-9 s on 2 CPUs.
DependencyParameters=kill_invalid_depend
SchedulerParameters=batch_sched_delay=0
NodeName=$H NodeAddr=127.0.0.1 CPUs=$C RealMemory=$M State=UNKNOWN
PartitionName=main Nodes=$H Default=YES MaxTime=INFINITE State=UP
EOF

# SLURM_CONF for the daemons (and whatever they spawn) and for our sinfo/scontrol below.
export SLURM_CONF=$CONF
slurmctld -i -f "$CONF" || die "slurmctld failed to start; see $DIR/log/slurmctld.log"
slurmd -f "$CONF" || die "slurmd failed to start; see $DIR/log/slurmd.log"

state="" why="not idle after 30 s"
for ((i = 0; i < 60; i++)); do          # ~30 s
  # A daemon that died (e.g. ports 6817/6818 taken by another cluster) would leave sinfo
  # talking to someone else's controller: require our own daemons to be alive.
  if ((i >= 2)) && ! { pid_of slurmctld && pid_of slurmd; } >/dev/null; then
    why="slurmctld or slurmd exited"; state=""; break
  fi
  state=$(sinfo -h -n "$H" -o %t 2>/dev/null || true)
  case $state in
    idle) ((i >= 2)) && break ;;   # exactly idle: "idle*" means not responding
    down*|drain*) scontrol update nodename="$H" state=resume >/dev/null 2>&1 || true ;;
  esac
  sleep 0.5
done
if [[ $state != idle ]]; then
  {
    echo "slurm-single-node: node $H $why (state: '${state:-none}'); log tails:"
    for f in "$DIR/log/slurmctld.log" "$DIR/log/slurmd.log"; do echo "== $f"; tail -n 20 "$f" 2>/dev/null || true; done
  } >&2
  down
  exit 1
fi
log "node $H idle (CPUs=$C RealMemory=$M) after ~$((i / 2)) s; config $CONF"
echo "export SLURM_CONF=$CONF"
