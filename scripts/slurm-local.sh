#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for the tests of the Slurm
# executor (tests/suite/slurm.rs) and for trying `tessera sweep --executor slurm`
# without a cluster.
#
#   scripts/slurm-local.sh up     install (apt-get) when missing, write the
#                                 configuration, start munged, slurmctld and
#                                 slurmd, wait until the node is idle
#   scripts/slurm-local.sh down   cancel every job, wait for the queue to
#                                 drain, stop the daemons by their pid files
#   scripts/slurm-local.sh env    print the line that points Slurm's commands
#                                 at this cluster (eval "$(… env)")
#
# Everything lives in $TESSERA_SLURM_DIR (default /tmp/tessera-slurm): the
# configuration, the daemons' state, logs and pid files, munge's socket. The
# commands find the cluster through SLURM_CONF=$TESSERA_SLURM_DIR/slurm.conf;
# /etc/slurm is not touched, so a real installation is not disturbed.
#
# Measured on this machine kind (Debian 12, Slurm 22.05, root, no systemd,
# no cgroups): the packages install in about 10 s and do not start their
# services (policy-rc.d), so the daemons are started here directly;
# proctrack/linuxproc and task/none (no cgroups); no accounting database
# (sacct is unavailable; jobcomp/filetxt keeps a record of every finished
# job); MailProg=/bin/true silences a configuration error; MinJobAge=3600
# keeps finished jobs visible to squeue/scontrol; EnforcePartLimits=ALL makes
# an impossible request fail at submission instead of pending forever; the
# node declares RealMemory so that --mem is accepted.
set -euo pipefail

DIR=${TESSERA_SLURM_DIR:-/tmp/tessera-slurm}
CONF=$DIR/slurm.conf
CTLD_PORT=${TESSERA_SLURM_CTLD_PORT:-16817}
SLURMD_PORT=${TESSERA_SLURM_SLURMD_PORT:-16818}
export SLURM_CONF=$CONF

log() { echo "slurm-local: $*" >&2; }
die() { log "error: $*"; exit 1; }

install_packages() {
    local missing=()
    command -v slurmctld >/dev/null || missing+=(slurmctld)
    command -v slurmd >/dev/null || missing+=(slurmd)
    command -v sbatch >/dev/null || missing+=(slurm-client)
    command -v munged >/dev/null || missing+=(munge)
    if [ ${#missing[@]} -gt 0 ]; then
        [ "$(id -u)" = 0 ] || die "missing ${missing[*]} and not root: cannot apt-get install them"
        log "installing ${missing[*]} (apt-get)"
        export DEBIAN_FRONTEND=noninteractive
        apt-get install -y -qq --no-install-recommends "${missing[@]}" >"$DIR/apt.log" 2>&1 || {
            apt-get update -qq >>"$DIR/apt.log" 2>&1 &&
                apt-get install -y -qq --no-install-recommends "${missing[@]}" >>"$DIR/apt.log" 2>&1
        } || die "apt-get install ${missing[*]} failed (see $DIR/apt.log)"
    fi
}

# Is the process in pid file $1 alive?
alive() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

# Stop the daemon of pid file $1 (TERM, then KILL after 10 s).
stop_pid() {
    local f=$1 pid
    [ -f "$f" ] || return 0
    pid=$(cat "$f")
    if kill -0 "$pid" 2>/dev/null; then
        kill "$pid" 2>/dev/null || true
        for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$f"
}

write_config() {
    local host cpus mem
    host=$(hostname -s)
    cpus=$(nproc)
    mem=$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.8 }' /proc/meminfo)
    mkdir -p "$DIR/state" "$DIR/spool" "$DIR/munge" "$DIR/log"
    cat >"$CONF" <<EOF
# Written by scripts/slurm-local.sh: a one-node test cluster.
ClusterName=tessera-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$DIR/munge/munge.socket
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/filetxt
JobCompLoc=$DIR/log/jobcomp.txt
MailProg=/bin/true
MinJobAge=3600
EnforcePartLimits=ALL
ReturnToService=2
KillWait=${TESSERA_SLURM_KILL_WAIT:-10}
SchedulerParameters=sched_interval=1
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
}

up() {
    mkdir -p "$DIR"
    install_packages
    # Leftovers of an earlier cluster (a killed test): stop them first.
    stop_pid "$DIR/slurmd.pid"
    stop_pid "$DIR/slurmctld.pid"
    stop_pid "$DIR/munged.pid"
    write_config
    [ -r /etc/munge/munge.key ] || mungekey --create >/dev/null 2>&1 ||
        die "no munge key (/etc/munge/munge.key) and mungekey could not create one"
    munged --force --socket="$DIR/munge/munge.socket" --pid-file="$DIR/munged.pid" \
        --log-file="$DIR/log/munged.log" --seed-file="$DIR/munge/munged.seed" ||
        die "munged did not start (see $DIR/log/munged.log)"
    slurmctld -c ||
        die "slurmctld did not start (see $DIR/log/slurmctld.log)"
    slurmd ||
        die "slurmd did not start (see $DIR/log/slurmd.log)"
    local state=""
    for _ in $(seq 300); do
        state=$(sinfo -h -o '%t' 2>/dev/null | head -n 1 || true)
        [ "$state" = idle ] && break
        sleep 0.1
    done
    [ "$state" = idle ] || die "the node is not idle after 30 s (sinfo: '${state}'; see $DIR/log/)"
    log "up: one node ($(nproc) CPUs), partition debug; export SLURM_CONF=$CONF"
}

down() {
    if alive "$DIR/slurmctld.pid"; then
        scancel --full --quiet --user="$(id -un)" 2>/dev/null || true
        for _ in $(seq 300); do
            [ -z "$(squeue -h -t PD,R,CG,S,CF -o '%i' 2>/dev/null)" ] && break
            sleep 0.1
        done
    fi
    stop_pid "$DIR/slurmd.pid"
    stop_pid "$DIR/slurmctld.pid"
    stop_pid "$DIR/munged.pid"
    log "down"
}

case "${1:-}" in
    up) up ;;
    down) down ;;
    env) echo "export SLURM_CONF=$CONF" ;;
    *) echo "usage: $0 up|down|env" >&2; exit 2 ;;
esac
