#!/usr/bin/env bash
# A private single-node Slurm (munged + slurmctld + slurmd) living entirely in one directory,
# started and stopped by the test that needs it (no systemd, nothing in /etc or /var). See
# docs/slurm.md.
#
#   local_slurm.sh start DIR   writes DIR/etc/slurm.conf and a munge key, starts munged,
#                              slurmctld and slurmd, waits (<= ~30 s) until the node is idle and
#                              writes DIR/env.sh; `source DIR/env.sh`, then sbatch/squeue/scancel/
#                              sinfo/scontrol talk to this Slurm (there is no accounting: no sacct).
#   local_slurm.sh stop DIR    cancels what is still queued, stops the daemons started in DIR and
#                              waits for them to exit; safe to call twice or after a failed start.
#
# Exit codes: 0 done; 2 usage (bad arguments, DIR already running); 3 Slurm could not start here
# (a one-line reason and the tail of the relevant log on stderr, the reason also in
# DIR/start-failed.txt; everything started was stopped again).
#
# Slurm runs as root (SlurmUser=SlurmdUser=root): it needs root to run jobs, and it is a test
# fixture, not a shared cluster. The ports are free ones, not 6817/6818, so that a system Slurm on
# the same host does not clash, and two instances (two DIRs) can run at once.
set -Eeuo pipefail

readonly CANNOT_START=3
readonly NODE_WAIT_S=30
readonly STOP_WAIT_S=15
me=$(basename "$0")

usage() {
  echo "usage: $me start DIR | $me stop DIR" >&2
  exit 2
}

[ $# -eq 2 ] || usage
action=$1
case $action in start | stop) ;; *) usage ;; esac
[ -n "$2" ] || usage
# slurm.conf's AuthInfo is a comma-separated list and munge's socket path is limited to 107
# bytes, so DIR is kept to plain characters and a short length.
case $2 in *[!A-Za-z0-9._/+-]*)
  echo "$me: DIR may contain only letters, digits and ._/+- : '$2'" >&2
  exit 2
  ;;
esac
if [ "$action" = start ]; then
  mkdir -p "$2"
fi
if [ ! -d "$2" ]; then
  # stop on a directory that is gone: nothing of ours can be running from it.
  [ "$action" = stop ] && exit 0
  usage
fi
dir=$(cd "$2" && pwd -P)

conf=$dir/etc/slurm.conf
munge_dir=$dir/munge
munge_socket=$munge_dir/munge.socket
run_dir=$dir/run
log_dir=$dir/log
readonly daemons=(slurmd slurmctld munged)

# --- finding and stopping what this DIR started ----------------------------------------------

# (Bash builtins only, no cat/tr per process: a fork costs here, and stop scans all of /proc.)

alive() { # the process exists and is not a zombie
  local stat
  { read -r stat <"/proc/$1/stat"; } 2>/dev/null || return 1
  stat=${stat##*) }
  stat=${stat%% *}
  [ "$stat" != Z ] && [ "$stat" != X ]
}

comm_of() { # sets comm to the process's name, empty when it is gone
  comm=
  { read -r comm <"/proc/$1/comm"; } 2>/dev/null || true
}

ours() { # the process was started from this DIR: its command line names our conf or munge socket
  local -a words=()
  local comm
  { mapfile -d '' words <"/proc/$1/cmdline"; } 2>/dev/null || return 1
  case " ${words[*]} " in *"$conf"* | *"$munge_socket"*) return 0 ;; esac
  # slurmstepd (a job's step daemon) and slurmscriptd (slurmctld's helper) have a bare command
  # line but inherit the environment, SLURM_CONF included, of the daemon that started them.
  comm_of "$1"
  case $comm in slurmstepd | slurmscriptd) ;; *) return 1 ;; esac
  { mapfile -d '' words <"/proc/$1/environ"; } 2>/dev/null || return 1
  local w
  for w in "${words[@]}"; do
    [ "$w" = "SLURM_CONF=$conf" ] && return 0
  done
  return 1
}

pid_of() { # pid of daemon $1 from its pid file, if that process is alive and ours
  local pid=
  { read -r pid <"$run_dir/$1.pid"; } 2>/dev/null || true
  case $pid in '' | *[!0-9]*) return 0 ;; esac
  if alive "$pid" && ours "$pid"; then echo "$pid"; fi
}

stray_pids() { # our daemons without a (valid) pid file, e.g. after a failed start, and their helpers
  local p pid comm
  for p in /proc/[0-9]*; do
    pid=${p#/proc/}
    if [ "$pid" = $$ ] || [ "$pid" = "$BASHPID" ]; then continue; fi
    comm_of "$pid"
    case $comm in
      slurmd | slurmctld | munged | slurmstepd | slurmscriptd) ;;
      *) continue ;;
    esac
    if alive "$pid" && ours "$pid"; then echo "$pid"; fi
  done
}

terminate() { # SIGTERM the pids, wait up to STOP_WAIT_S, then SIGKILL what is left
  local pid left deadline=$((SECONDS + STOP_WAIT_S))
  [ $# -gt 0 ] || return 0
  kill -TERM "$@" 2>/dev/null || true
  while :; do
    left=()
    for pid in "$@"; do
      if alive "$pid"; then left+=("$pid"); fi
    done
    [ ${#left[@]} -gt 0 ] || return 0
    if [ $SECONDS -ge $deadline ]; then
      echo "$me: stop: ${left[*]} still running after ${STOP_WAIT_S} s, sending SIGKILL" >&2
      kill -KILL "${left[@]}" 2>/dev/null || true
      sleep 0.5
      return 0
    fi
    sleep 0.2
  done
}

stop_all() {
  local pids=() pid d
  # Jobs still queued or running: cancel them while slurmctld is there to do it, so that their
  # slurmstepds and processes go away too (bounded; the stray scan below catches the rest).
  if [ -n "$(pid_of slurmctld)" ] && [ -f "$conf" ]; then
    if SLURM_CONF=$conf timeout 10 scancel --user="$(id -un)" >/dev/null 2>&1; then
      local deadline=$((SECONDS + 10))
      while [ $SECONDS -lt $deadline ] &&
        [ -n "$(SLURM_CONF=$conf timeout 5 squeue -h -o %i 2>/dev/null || true)" ]; do
        sleep 0.5
      done
    fi
  fi
  # Slurm's daemons first (they may still talk to munged while they shut down), then munged.
  for d in slurmd slurmctld; do
    pid=$(pid_of "$d")
    if [ -n "$pid" ]; then pids+=("$pid"); fi
  done
  terminate "${pids[@]}"
  # shellcheck disable=SC2046 # word splitting of the pid list is intended
  terminate $(stray_pids | grep -vxF "$(pid_of munged)" || true)
  pid=$(pid_of munged)
  if [ -n "$pid" ]; then terminate "$pid"; fi
  # shellcheck disable=SC2046
  terminate $(stray_pids)
  for d in "${daemons[@]}"; do rm -f "$run_dir/$d.pid"; done
}

if [ "$action" = stop ]; then
  stop_all
  remaining=$(stray_pids | tr '\n' ' ')
  if [ -n "$remaining" ]; then
    echo "$me: stop: processes started from $dir still running: $remaining" >&2
    exit 1
  fi
  exit 0
fi

# --- start ---------------------------------------------------------------------------------

for d in "${daemons[@]}"; do
  if [ -n "$(pid_of "$d")" ]; then
    echo "$me: $d from $dir is already running (stop it first)" >&2
    exit 2
  fi
done
rm -f "$dir/start-failed.txt" "$dir/env.sh"

fail() { # fail REASON [LOG...]: one line of reason, the logs' tails, stop everything, exit 3
  trap - ERR
  # Stop first and print last, so that a closed stderr (SIGPIPE) cannot leave daemons running.
  trap '' PIPE
  local reason=$1 log message
  shift
  message="$me: Slurm could not start here: $reason"
  for log in "$@"; do
    if [ -s "$log" ]; then
      message+=$'\n'"--- last lines of $log:"$'\n'"$(tail -n 15 "$log" 2>&1)"
    fi
  done
  echo "$reason" >"$dir/start-failed.txt" 2>/dev/null || true
  stop_all >/dev/null 2>&1 || true
  echo "$message" >&2 || true
  exit $CANNOT_START
}
trap 'fail "unexpected error at line $LINENO: $BASH_COMMAND"' ERR

for tool in munged munge unmunge slurmctld slurmd sinfo scontrol python3; do
  command -v "$tool" >/dev/null ||
    fail "$tool is not installed (scripts/setup.sh installs slurm-wlm and munge)"
done
[ "$(id -u)" -eq 0 ] || fail "needs root (slurmd runs the jobs and SlurmUser=SlurmdUser=root)"
# Unix socket paths (munge's, slurmd's per-step ones in DIR/spool) have at most 107 bytes.
[ ${#dir} -le 64 ] || fail "DIR is longer than 64 characters, too long for unix socket paths: $dir"
# munged wants its socket's directory and every parent searchable by all (see below).
parent=$dir
while parent=$(dirname "$parent") && [ "$parent" != / ]; do
  [ "$(($(stat -c %#a "$parent") & 1))" -eq 1 ] ||
    fail "$parent is not searchable by all, which munged requires of its socket's parents: use a DIR under /tmp"
done

host=$(hostname -s)
[ -n "$host" ] || fail "hostname -s is empty"
cpus=$(nproc)
# RealMemory in MB: half of what is available now, so that slurmd never finds less than that.
avail_mb=$(awk '/^MemAvailable:/ { print int($2 / 1024) }' /proc/meminfo)
mem_mb=$((avail_mb / 2))
[ "$mem_mb" -ge 1 ] || mem_mb=1

# munged refuses a key, socket, log or seed in a directory that others can write (unless
# sticky), and a socket in a directory that not everyone can search ("Socket is inaccessible:
# execute permissions for all required"): DIR and DIR/munge become 0755-like (mktemp -d makes
# 0700); the key itself is 0400. DIR's parents must be searchable by all too (/tmp is).
chmod go-w,a+x "$dir"
# A DIR used before starts afresh: no recovered jobs, nodes or old log lines.
rm -rf "$dir/state" "$dir/spool" "$log_dir" "$munge_dir"
mkdir -p "$dir/etc" "$dir/state" "$dir/spool" "$run_dir" "$log_dir" "$munge_dir"
chmod 0755 "$munge_dir"
chmod 0700 "$dir/state" "$dir/spool"

# Two free TCP ports (held open together so that they differ), for slurmctld and slurmd.
read -r ctld_port slurmd_port < <(python3 -c '
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks:
    s.bind(("", 0))
print(*(s.getsockname()[1] for s in socks))
') || fail "python3 found no free ports"

# --- munge ---
key=$munge_dir/munge.key
rm -f "$key"
if ! mungekey --create --keyfile="$key" >"$log_dir/mungekey.out" 2>&1; then
  dd if=/dev/urandom of="$key" bs=1024 count=1 status=none ||
    fail "could not create a munge key" "$log_dir/mungekey.out"
fi
chmod 0400 "$key"
munged --socket="$munge_socket" --key-file="$key" --pid-file="$run_dir/munged.pid" \
  --log-file="$log_dir/munged.log" --seed-file="$munge_dir/munged.seed" \
  </dev/null >"$log_dir/munged.out" 2>&1 ||
  fail "munged did not start" "$log_dir/munged.out" "$log_dir/munged.log"
# munged returns once its socket is ready; check that it encodes and decodes.
munge -n -S "$munge_socket" 2>"$log_dir/munge-check.out" |
  unmunge -S "$munge_socket" >/dev/null 2>>"$log_dir/munge-check.out" ||
  fail "munged is running but munge | unmunge fails" "$log_dir/munge-check.out" "$log_dir/munged.log"

# --- slurm.conf ---
: >"$dir/etc/plugstack.conf"
cat >"$conf" <<EOF
# Written by scripts/slurm/local_slurm.sh: a private single-node Slurm for tests (docs/slurm.md).
ClusterName=ferro-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$munge_socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$run_dir/slurmctld.pid
SlurmdPidFile=$run_dir/slurmd.pid
SlurmctldLogFile=$log_dir/slurmctld.log
SlurmdLogFile=$log_dir/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$dir/etc/plugstack.conf
MailProg=/bin/true
# No cgroups (a container or sandbox seldom lets a daemon manage them): processes are tracked
# through /proc, tasks are not bound, nothing is gathered or accounted.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
# Cores are the consumable resource, so a 1-CPU array task takes one core and 2 cores run 2 tasks.
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# The node counts as what this file says (not less than slurmd detects, e.g. in a VM), and it is
# back in service as soon as slurmd registers.
SlurmdParameters=config_overrides
ReturnToService=2
SlurmctldTimeout=10
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=300
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=ferro Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$conf

# --- slurmctld, slurmd ---
wait_pid() { # wait_pid DAEMON LOG...: until its pid file names a live process (<= 10 s)
  local d=$1 deadline=$((SECONDS + 10))
  shift
  until [ -n "$(pid_of "$d")" ]; do
    [ $SECONDS -lt $deadline ] || fail "$d exited or wrote no pid file" "$@"
    sleep 0.2
  done
}
slurmctld -f "$conf" </dev/null >"$log_dir/slurmctld.out" 2>&1 ||
  fail "slurmctld did not start" "$log_dir/slurmctld.out" "$log_dir/slurmctld.log"
wait_pid slurmctld "$log_dir/slurmctld.out" "$log_dir/slurmctld.log"
slurmd -f "$conf" </dev/null >"$log_dir/slurmd.out" 2>&1 ||
  fail "slurmd did not start" "$log_dir/slurmd.out" "$log_dir/slurmd.log"
wait_pid slurmd "$log_dir/slurmd.out" "$log_dir/slurmd.log"

# Until the node is idle: slurmctld answers and slurmd has registered.
wait_started=$SECONDS
deadline=$((wait_started + NODE_WAIT_S))
state=
while :; do
  [ -n "$(pid_of slurmctld)" ] || fail "slurmctld exited" "$log_dir/slurmctld.out" "$log_dir/slurmctld.log"
  [ -n "$(pid_of slurmd)" ] || fail "slurmd exited" "$log_dir/slurmd.out" "$log_dir/slurmd.log"
  state=$(timeout 10 sinfo -h -N -n "$host" -o %t 2>"$log_dir/sinfo.out" || true)
  [ "$state" = idle ] && break
  # Drained or invalid does not pass by itself (down may: ReturnToService=2).
  case $state in drain* | drng* | inval* | fail*) deadline=0 ;; esac
  if [ $SECONDS -ge $deadline ]; then
    [ -n "$state" ] || state="not known ($(head -n 1 "$log_dir/sinfo.out"))"
    reason=$(timeout 10 sinfo -h -N -n "$host" -o %E 2>/dev/null || true)
    case $reason in '' | none) reason= ;; *) reason=", reason: $reason" ;; esac
    fail "node $host is $state$reason, not idle, after $((SECONDS - wait_started)) s" \
      "$log_dir/slurmd.log" "$log_dir/slurmctld.log"
  fi
  sleep 0.5
done

cat >"$dir/env.sh" <<EOF
# Written by scripts/slurm/local_slurm.sh: source it (bash) to use the private Slurm in
# $dir (sbatch, squeue, scancel, sinfo, scontrol).
export SLURM_CONF=$conf
# Settings from an enclosing Slurm that would send jobs elsewhere.
unset SLURM_CLUSTERS SBATCH_CLUSTERS SBATCH_PARTITION SBATCH_ACCOUNT SBATCH_QOS SBATCH_RESERVATION
EOF
trap - ERR
echo "$me: Slurm is up in $dir (node $host, $cpus CPUs, partition ferro, ports $ctld_port/$slurmd_port)"
