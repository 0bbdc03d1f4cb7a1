#!/usr/bin/env bash
# A single-node Slurm cluster on localhost, for tests and CI.
# Made for Debian 12 as root with no init system and no usable cgroups
# (see shared/reference/slurm.md for why each setting is what it is).
#
#   scripts/slurm-local.sh ensure   bring it up (idempotent); exit 2 with a reason if it cannot
#   scripts/slurm-local.sh stop     stop slurmd, slurmctld and munged (harmless when not running)
set -euo pipefail

export PATH="$PATH:/usr/sbin:/sbin"
export DEBIAN_FRONTEND=noninteractive

MARK="# Written by triax scripts/slurm-local.sh (remove this line to keep hand edits)."
CONF=/etc/slurm/slurm.conf
LOG_DIR=/var/log/slurm
CTLD_SPOOL=/var/spool/slurmctld
SLURMD_SPOOL=/var/spool/slurmd
MUNGE_KEY=/etc/munge/munge.key
MUNGE_LOG=/var/log/munge/munged.log
PKGS=(slurmctld slurmd slurm-client munge)
WAIT_S=30

T0=$(date +%s.%N)
since() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }
say() { echo "slurm-local: $*"; }

# Print the tail of each named log to stderr.
tails() {
  local f
  for f in "$@"; do
    [[ -s $f ]] || continue
    echo "--- last lines of $f:" >&2
    tail -n 15 "$f" >&2
  done
}

die() {
  echo "slurm-local: $1" >&2
  shift
  tails "$@"
  exit 2
}

# Pids whose process name is exactly $1, zombies left out (PID 1 here reaps them
# only after a second or so). Read from /proc: procps may be missing.
pids_of() {
  local d s c st
  for d in /proc/[0-9]*; do
    read -r s 2>/dev/null <"$d/stat" || continue
    c=${s#*\(} c=${c%\)*} st=${s##*\) } st=${st%% *}
    [[ $c == "$1" && $st != [ZX] ]] && echo "${d#/proc/}"
  done
  return 0
}
running() { [[ -n $(pids_of "$1") ]]; }

# Is something listening on slurmctld's port 6817 (0x1AA1)? Read from /proc, as a
# probe connection would log "Zero Bytes were transmitted" in slurmctld.log.
ctld_listening() {
  grep -Eqs '^ *[0-9]+: [0-9A-F]+:1AA1 [0-9A-F]+:[0-9A-F]+ 0A ' /proc/net/tcp /proc/net/tcp6
}

# Node lines "NAME STATE" from the controller; empty when it does not answer.
# With our config, look at the port first: sinfo retries a closed one for 9 s.
node_states() {
  command -v sinfo >/dev/null || return 0
  ours && ! ctld_listening && return 0
  timeout 10 sinfo -h -N -o '%N %T' 2>/dev/null || true
}
node_usable() { node_states | grep -Eq ' (idle|mixed|allocated|completing)$'; }

ours() { [[ -f $CONF ]] && grep -qxF "$MARK" "$CONF"; }

daemons_up() { running munged && running slurmctld && running slurmd; }

# TERM the processes named in $@ together (each takes 1-2 s to exit), KILL after 10 s.
stop_names() {
  local name pids=() i
  for name in "$@"; do
    # shellcheck disable=SC2207
    pids+=($(pids_of "$name"))
  done
  ((${#pids[@]})) || return 0
  kill -TERM "${pids[@]}" 2>/dev/null || true
  for ((i = 0; i < 100; i++)); do
    any_running "$@" || return 0
    sleep 0.1
  done
  for name in "$@"; do
    # shellcheck disable=SC2046
    kill -KILL $(pids_of "$name") 2>/dev/null || true
  done
}
any_running() {
  local name
  for name in "$@"; do
    running "$name" && return 0
  done
  return 1
}

lock() {
  if command -v flock >/dev/null; then
    exec 9>/run/slurm-local.lock
    flock -w 120 9 || die "another slurm-local.sh holds /run/slurm-local.lock"
  fi
}

cmd_stop() {
  local name stopped=()
  for name in slurmd slurmstepd slurmctld munged; do
    running "$name" && stopped+=("$name")
  done
  if ((${#stopped[@]})); then
    [[ $(id -u) -eq 0 ]] || die "not running as root: cannot stop ${stopped[*]}"
    lock
    stop_names "${stopped[@]}"
    say "stopped ${stopped[*]} in $(since "$T0") s"
  else
    say "nothing was running"
  fi
}

install_pkgs() {
  local log=$LOG_DIR/install.log t
  t=$(date +%s.%N)
  command -v apt-get >/dev/null || die "slurmctld is not installed and there is no apt-get to install it"
  # Try with the package lists we have; update them only if that fails.
  if ! apt-get install -y -q --no-install-recommends "${PKGS[@]}" >"$log" 2>&1; then
    apt-get update -q >>"$log" 2>&1 || true
    apt-get install -y -q --no-install-recommends "${PKGS[@]}" >>"$log" 2>&1 ||
      die "apt-get install ${PKGS[*]} failed" "$log"
  fi
  DID+=("installed ${PKGS[*]} in $(since "$t") s")
}

# Print the slurm.conf this script wants for this machine.
render_conf() {
  local host hw cpus sockets cores threads mem
  host=$(hostname -s)
  hw=$(slurmd -C 2>/dev/null | head -n 1) || true
  field() { sed -n "s/.*[[:space:]]$1=\([^[:space:]]*\).*/\1/p" <<<"$hw"; }
  cpus=$(field CPUs)
  sockets=$(field SocketsPerBoard)
  cores=$(field CoresPerSocket)
  threads=$(field ThreadsPerCore)
  mem=$(field RealMemory)
  [[ -n $cpus && -n $sockets && -n $cores && -n $threads && -n $mem ]] ||
    die "cannot read the node's hardware from 'slurmd -C' (got: ${hw:-nothing})"
  mem=$((mem * 95 / 100)) # a little below what slurmd sees, or it drains the node
  cat <<EOF
$MARK
# Single-node cluster on localhost for tests; regenerated when it changes.
ClusterName=triax-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=$CTLD_SPOOL
SlurmdSpoolDir=$SLURMD_SPOOL
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=$LOG_DIR/slurmctld.log
SlurmdLogFile=$LOG_DIR/slurmd.log
# No cgroups here: track processes through /proc, bind nothing.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$LOG_DIR/jobcomp.log
MpiDefault=none
# Share the node between jobs by core (select/linear would run one job at a time).
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# Start array tasks at once, not in waves every 3 s; keep finished jobs visible 10 min.
SchedulerParameters=batch_sched_delay=0
MinJobAge=600
# A node that was down comes back by itself when its slurmd registers.
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus Sockets=$sockets CoresPerSocket=$cores ThreadsPerCore=$threads RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
}

# Write slurm.conf when absent, or ours and out of date; sets CHANGED=1 when it wrote it.
write_conf() {
  local want
  CHANGED=0
  if [[ -f $CONF ]] && ! ours; then
    DID+=("kept $CONF (not written by this script)")
    return 0
  fi
  want=$(render_conf) || exit 2
  [[ -f $CONF && $(cat "$CONF") == "$want" ]] && return 0
  mkdir -p "$(dirname "$CONF")"
  printf '%s\n' "$want" >"$CONF.tmp"
  mv -f "$CONF.tmp" "$CONF"
  DID+=("wrote $CONF")
  CHANGED=1
}

start_munged() {
  install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
  install -d -o munge -g munge -m 0755 /run/munge
  if [[ ! -s $MUNGE_KEY ]]; then
    install -d -m 0755 "$(dirname "$MUNGE_KEY")"
    mungekey --create --keyfile="$MUNGE_KEY" 2>/dev/null ||
      dd if=/dev/urandom of="$MUNGE_KEY" bs=1024 count=1 status=none
    DID+=("created $MUNGE_KEY")
  fi
  chown munge:munge "$MUNGE_KEY"
  chmod 0400 "$MUNGE_KEY"
  if ! running munged; then
    rm -f /run/munge/munge.socket.2 /run/munge/munge.socket.2.lock /run/munge/munged.pid
    runuser -u munge -- munged </dev/null 9>&- >"$LOG_DIR/munged.out" 2>&1 ||
      die "munged did not start" "$LOG_DIR/munged.out" "$MUNGE_LOG"
    STARTED+=(munged)
  fi
  local i
  for ((i = 0; i < 50; i++)); do
    munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && return 0
    sleep 0.1
  done
  die "munged runs but does not answer (munge -n | unmunge fails)" "$MUNGE_LOG"
}

start_slurm_daemon() {
  local name=$1
  running "$name" && return 0
  "$name" </dev/null 9>&- >"$LOG_DIR/$name.out" 2>&1 ||
    die "$name did not start" "$LOG_DIR/$name.out" "$LOG_DIR/$name.log"
  STARTED+=("$name")
}

cmd_ensure() {
  # Already up? For a cluster this script made, the local daemons must be alive too:
  # the controller still shows a dead slurmd's node idle for minutes.
  if { ! ours || daemons_up; } && node_usable; then
    say "already running ($(node_states | tr '\n' ' ' | sed 's/ $//')), checked in $(since "$T0") s"
    return 0
  fi
  [[ $(id -u) -eq 0 ]] || die "not running as root: cannot install or start Slurm here"
  # One ensure or stop at a time; another may have finished the work meanwhile.
  lock
  if daemons_up && node_usable; then
    say "already running ($(node_states | tr '\n' ' ' | sed 's/ $//')), after waiting for another run, $(since "$T0") s"
    return 0
  fi

  DID=() STARTED=()
  mkdir -p "$LOG_DIR"
  local c
  for c in slurmctld slurmd sinfo munged; do
    if ! command -v "$c" >/dev/null; then
      install_pkgs
      break
    fi
  done

  write_conf
  if ((CHANGED)); then
    # A running daemon would keep the old configuration.
    stop_names slurmd slurmctld
  fi
  if [[ -f /etc/slurm/cgroup.conf ]]; then
    echo "slurm-local: warning: /etc/slurm/cgroup.conf exists; slurmd 22.05 may refuse to start with it" >&2
  fi
  install -d -m 0755 "$CTLD_SPOOL" "$SLURMD_SPOOL"

  local t
  t=$(date +%s.%N)
  start_munged
  start_slurm_daemon slurmctld
  start_slurm_daemon slurmd

  # Wait for the node to be usable; resume it if it comes back down or drained.
  local i states='' resumed=0 hup=0 host name
  host=$(hostname -s)
  [[ " ${STARTED[*]} " == *" slurmd "* ]] && hup=1 # a fresh slurmd registers by itself
  for ((i = 0; i < WAIT_S * 5; i++)); do
    node_usable && break
    for name in munged slurmctld slurmd; do
      running "$name" ||
        die "$name exited while starting" "$LOG_DIR/$name.out" "$LOG_DIR/$name.log" "$MUNGE_LOG"
    done
    states=$(node_states)
    if ((!hup)) && grep -q ' unknown' <<<"$states"; then
      # A fresh slurmctld waits ~4 s for an old slurmd; HUP makes it register now.
      # shellcheck disable=SC2046
      kill -HUP $(pids_of slurmd) 2>/dev/null || true
      hup=1
    fi
    if ((!resumed)) && grep -Eq ' .*(down|drain|fail)' <<<"$states"; then
      scontrol update nodename="$host" state=resume >/dev/null 2>&1 || true
      resumed=1
      DID+=("resumed node $host")
    fi
    sleep 0.2
  done
  node_usable ||
    die "no usable node after ${WAIT_S} s (sinfo: $(node_states | tr '\n' ' ')${states:+; last seen: $states})" \
      "$LOG_DIR/slurmctld.log" "$LOG_DIR/slurmd.log"

  local what=''
  ((${#DID[@]})) && what=$(printf '%s; ' "${DID[@]}")
  if ((${#STARTED[@]})); then
    what+="started ${STARTED[*]}"
  else
    what+="daemons were running"
  fi
  say "$what; node $(node_states | tr '\n' ' ' | sed 's/ $//') after $(since "$t") s (total $(since "$T0") s)"
}

case ${1:-} in
ensure) cmd_ensure ;;
stop) cmd_stop ;;
*)
  echo "usage: $0 ensure|stop" >&2
  exit 64
  ;;
esac
