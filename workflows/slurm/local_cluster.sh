#!/usr/bin/env bash
# A throwaway single-node Slurm cluster on this machine, for testing the Slurm profile for real
# (tests/test_slurm.py; README "Running on Slurm").  As root:
#
#   workflows/slurm/local_cluster.sh start   # munged + slurmctld + slurmd in $DIR, waits for the node to be idle
#   workflows/slurm/local_cluster.sh start --accounting   # also a MariaDB and slurmdbd: sacct works, as at a site
#   workflows/slurm/local_cluster.sh status
#   workflows/slurm/local_cluster.sh stop    # cancels its jobs, stops the daemons (by their pid files), removes $DIR
#
# DIR is $ROCKDYN_SLURM_DIR, default /tmp/rockdyn-slurm.  Everything lives there: slurm.conf, the munge key and
# socket, state and spool dirs, logs, pid files.  Nothing is left running after `stop`.
#
# One file outside $DIR: /etc/slurm/slurm.conf, a symlink to $DIR/etc/slurm.conf, removed by `stop`.  The
# clients need the config at its compiled-in path: the Slurm executor's job step (snakemake-executor-plugin-
# slurm-jobstep) drops every SLURM_* variable but the job's identity, SLURM_CONF too, before the `srun` it runs
# inside the job, and that srun then finds no config ("fetch_config: DNS SRV lookup failed").  A real site has
# its slurm.conf there (or configless).  `start` refuses to run if /etc/slurm/slurm.conf exists and is not its
# own symlink: that machine has a Slurm of its own.
#
# The cluster: one node (this host, NodeAddr 127.0.0.1) with the CPUs and memory `slurmd -C` reports (memory
# less 10 %, or ROCKDYN_SLURM_MEM_MB), one partition `local` (Default=YES, no time limit), CPUs and memory as
# consumable resources (select/cons_tres, CR_CPU_Memory) so that jobs run side by side as they fit.  It works in
# a container or VM without systemd or cgroups: proctrack/linuxproc, task/none, jobacct_gather/none, no cgroup.conf.
# Daemons run as root (SlurmUser=root), on ports ROCKDYN_SLURM_PORT (default 6817) and +1.
#
# Accounting.  By default none: AccountingStorageType=accounting_storage/none, so `sacct` answers "Slurm
# accounting storage is disabled", while `squeue` sees a finished job for MinJobAge (600 s here) after it ends:
# run Snakemake against it with `--slurm-status-command squeue`.  With --accounting, as at a real site: a
# MariaDB (mariadbd on 127.0.0.1, port +3, data in $DIR/mysql) behind slurmdbd (port +2), the cluster
# registered with sacctmgr, AccountingStorageType=accounting_storage/slurmdbd; `sacct` then reports every job,
# and the Slurm executor's default status command (sacct) works.  slurmdbd reads /etc/slurm/slurmdbd.conf
# only, so that is a symlink too while the cluster runs.
#
# Installs: only what is missing, by apt-get (Debian 12: Slurm 22.05, MariaDB 10.11): slurm-wlm and munge;
# with --accounting also slurmdbd, mariadb-server-core and mariadb-client-core (the daemon and client, not the
# mariadb-server package, whose service scripts this does not want).  ROCKDYN_SLURM_NO_INSTALL=1 makes
# anything missing an error instead.
set -euo pipefail

DIR=${ROCKDYN_SLURM_DIR:-/tmp/rockdyn-slurm}
PORT=${ROCKDYN_SLURM_PORT:-6817}
TIMEOUT=${ROCKDYN_SLURM_TIMEOUT:-60}   # seconds to wait for the node to be idle
CONF=/etc/slurm/slurm.conf             # where the clients look (see above)
DBDCONF=/etc/slurm/slurmdbd.conf       # where slurmdbd looks (--accounting)
ACCOUNTING=0

die() { echo "local_cluster: $*" >&2; exit 1; }
say() { echo "local_cluster: $*" >&2; }

ensure_installed() {
    local missing=() t
    for t in slurmctld slurmd munged sbatch squeue; do command -v $t >/dev/null || missing=(slurm-wlm munge); done
    if [ "$ACCOUNTING" = 1 ]; then
        command -v slurmdbd >/dev/null || missing+=(slurmdbd)
        { command -v mariadbd >/dev/null && command -v mariadb-install-db >/dev/null; } || missing+=(mariadb-server-core)
        command -v mariadb >/dev/null || missing+=(mariadb-client-core)
    fi
    [ ${#missing[@]} = 0 ] && return
    [ "${ROCKDYN_SLURM_NO_INSTALL:-0}" = 1 ] && die "missing: ${missing[*]} (and ROCKDYN_SLURM_NO_INSTALL=1)"
    command -v apt-get >/dev/null || die "missing: ${missing[*]}, and no apt-get to install them"
    say "installing ${missing[*]} (apt-get)"
    apt-get update -q >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}" >&2
}

own_link() {   # is $1 absent, or a symlink into $DIR (this script's)?  Remove it then; else fail
    local link=$1 target=$2
    if [ -e "$link" ] || [ -L "$link" ]; then
        [ "$(readlink "$link" || true)" = "$target" ] \
            || die "$link exists and is not this script's: this machine has a Slurm of its own, not starting a test cluster"
        rm -f "$link"
    fi
}

start_accounting() {   # mariadbd, its database user, slurmdbd, the cluster registered
    local pw i
    mkdir -p "$DIR/mysql"
    mariadb-install-db --no-defaults --datadir="$DIR/mysql/data" --user=root --auth-root-authentication-method=socket \
        --skip-test-db </dev/null >"$DIR/log/mariadb-install.log" 2>&1 \
        || { tail -20 "$DIR/log/mariadb-install.log" >&2; return 1; }
    # mariadbd stays in the foreground: setsid, in the background, its own pid file
    setsid mariadbd --no-defaults --datadir="$DIR/mysql/data" --user=root --socket="$DIR/mysql/mysqld.sock" \
        --bind-address=127.0.0.1 --port=$((PORT + 3)) --skip-name-resolve --pid-file="$DIR/run/mariadbd.pid" \
        --log-error="$DIR/log/mariadbd.log" --innodb-buffer-pool-size=64M </dev/null >/dev/null 2>&1 &
    for i in $(seq 120); do
        mariadb --no-defaults --socket="$DIR/mysql/mysqld.sock" -u root -e "select 1" >/dev/null 2>&1 && break
        sleep 0.5
    done
    pw=$(head -c 12 /dev/urandom | od -An -tx1 | tr -d ' \n')
    mariadb --no-defaults --socket="$DIR/mysql/mysqld.sock" -u root -e "
        CREATE DATABASE slurm_acct_db;
        CREATE USER 'slurm'@'127.0.0.1' IDENTIFIED BY '$pw';
        GRANT ALL ON slurm_acct_db.* TO 'slurm'@'127.0.0.1';" \
        || { tail -20 "$DIR/log/mariadbd.log" >&2; return 1; }
    cat >"$DIR/etc/slurmdbd.conf" <<EOF
# written by workflows/slurm/local_cluster.sh --accounting
AuthType=auth/munge
AuthInfo=socket=$DIR/munge/munge.socket
DbdHost=localhost
DbdAddr=127.0.0.1
DbdPort=$((PORT + 2))
SlurmUser=root
PidFile=$DIR/run/slurmdbd.pid
LogFile=$DIR/log/slurmdbd.log
DebugLevel=info
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=$((PORT + 3))
StorageUser=slurm
StoragePass=$pw
StorageLoc=slurm_acct_db
EOF
    chmod 600 "$DIR/etc/slurmdbd.conf"
    ln -s "$DIR/etc/slurmdbd.conf" "$DBDCONF"
    slurmdbd </dev/null >>"$DIR/log/slurmdbd.out" 2>&1 || { tail -20 "$DIR/log/slurmdbd.log" >&2; return 1; }
    local t0=$SECONDS
    until sacctmgr -n list cluster >/dev/null 2>&1; do
        [ $((SECONDS - t0)) -lt 30 ] || { tail -20 "$DIR/log/slurmdbd.log" >&2; return 1; }
        sleep 0.5
    done
    sacctmgr -i add cluster rockdyn-local >/dev/null || { tail -20 "$DIR/log/slurmdbd.log" >&2; return 1; }
}

alive() {   # a process that exists and is not a zombie (an exited daemon not yet reaped by init)
    kill -0 "$1" 2>/dev/null && [ "$(awk '/^State:/ {print $2}' "/proc/$1/status" 2>/dev/null)" != Z ]
}

pid_of() {   # pid of a daemon from its pid file, if that process is alive
    local f="$DIR/run/$1.pid" p
    [ -s "$f" ] || return 1
    p=$(cat "$f")
    alive "$p" || return 1
    echo "$p"
}

stop_one() {   # TERM a daemon by its pid file, wait up to 15 s, then KILL
    local name=$1 p i
    p=$(pid_of "$name") || return 0
    kill -TERM "$p" 2>/dev/null || true
    for i in $(seq 150); do alive "$p" || return 0; sleep 0.1; done
    say "$name ($p) ignored SIGTERM, killing it"
    kill -KILL "$p" 2>/dev/null || true
}

write_conf() {
    local node cpus boards sockets cores threads mem
    local line
    line=$(slurmd -C | head -1)          # NodeName=vm CPUs=2 Boards=1 SocketsPerBoard=1 ... RealMemory=24105
    node=$(hostname -s)
    cpus=$(sed -n 's/.* CPUs=\([0-9]*\).*/\1/p' <<<"$line")
    boards=$(sed -n 's/.* Boards=\([0-9]*\).*/\1/p' <<<"$line")
    sockets=$(sed -n 's/.* SocketsPerBoard=\([0-9]*\).*/\1/p' <<<"$line")
    cores=$(sed -n 's/.* CoresPerSocket=\([0-9]*\).*/\1/p' <<<"$line")
    threads=$(sed -n 's/.* ThreadsPerCore=\([0-9]*\).*/\1/p' <<<"$line")
    mem=$(sed -n 's/.* RealMemory=\([0-9]*\).*/\1/p' <<<"$line")
    mem=${ROCKDYN_SLURM_MEM_MB:-$((mem * 9 / 10))}
    cat >"$DIR/etc/slurm.conf" <<EOF
# written by workflows/slurm/local_cluster.sh: a single-node test cluster, no accounting
ClusterName=rockdyn-local
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$DIR/munge/munge.socket
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# no systemd, no cgroups (containers, gVisor, plain VMs)
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
# CPUs and memory are what a job asks for (sbatch --cpus-per-task, --mem)
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerType=sched/backfill
# accounting: none (sacct has nothing to read), or slurmdbd (--accounting); squeue keeps a finished job for
# MinJobAge seconds either way
$(if [ "$ACCOUNTING" = 1 ]; then
    echo "AccountingStorageType=accounting_storage/slurmdbd"
    echo "AccountingStorageHost=localhost"
    echo "AccountingStoragePort=$((PORT + 2))"
    echo "AccountingStoragePass=$DIR/munge/munge.socket"   # the munge socket for slurmdbd traffic (not AuthInfo's)
else
    echo "AccountingStorageType=accounting_storage/none"
fi)
JobCompType=jobcomp/none
MinJobAge=600
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
KillWait=10
Waittime=0
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus Boards=$boards SocketsPerBoard=$sockets CoresPerSocket=$cores ThreadsPerCore=$threads RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
}

start() {
    [ "$(id -u)" = 0 ] || die "run as root (the daemons run as root in the test cluster)"
    ensure_installed
    local d
    for d in slurmd slurmctld slurmdbd mariadbd munged; do
        pid_of $d >/dev/null && die "a cluster is already running in $DIR; '$0 stop' first"
    done
    own_link "$CONF" "$DIR/etc/slurm.conf"
    own_link "$DBDCONF" "$DIR/etc/slurmdbd.conf"
    # $DIR is removed (start, stop) only if this script made it: a marker file in it
    if [ -e "$DIR" ] && [ ! -e "$DIR/.rockdyn-local-cluster" ]; then
        die "$DIR exists and is not a local_cluster.sh dir; set ROCKDYN_SLURM_DIR to a new path"
    fi
    rm -rf "$DIR"
    mkdir -p "$DIR"/{etc,state,spool,run,log,munge}
    touch "$DIR/.rockdyn-local-cluster"
    chmod 755 "$DIR/munge"   # munged: the socket dir must be searchable by all, writable by root only
    # munge: its own key, socket, pid and seed files in $DIR (the system's /etc/munge is left alone)
    dd if=/dev/urandom of="$DIR/munge/munge.key" bs=1024 count=1 status=none
    chmod 400 "$DIR/munge/munge.key"
    # --force: munged wants every dir above its socket searchable by all, and pytest's tmp dirs are 0700; the
    # clients all run as root here, so a warning (in munged.log) is enough
    munged --force --key-file="$DIR/munge/munge.key" --socket="$DIR/munge/munge.socket" \
        --pid-file="$DIR/run/munged.pid" --log-file="$DIR/log/munged.log" --seed-file="$DIR/munge/munged.seed" \
        </dev/null >>"$DIR/log/munged.out" 2>&1 || { cat "$DIR/log/munged.log" >&2 2>/dev/null; die "munged did not start"; }
    write_conf
    mkdir -p "$(dirname "$CONF")"
    ln -s "$DIR/etc/slurm.conf" "$CONF"
    if [ "$ACCOUNTING" = 1 ]; then
        start_accounting || { stop; die "accounting (mariadbd, slurmdbd) did not start"; }
    fi
    # the daemons fork into the background: none of them may hold the caller's stdout/stderr (a pipe of a
    # test's subprocess.run would never close)
    slurmctld -f "$CONF" -i </dev/null >>"$DIR/log/slurmctld.out" 2>&1 \
        || { tail -20 "$DIR/log/slurmctld.log" "$DIR/log/slurmctld.out" >&2; stop; die "slurmctld did not start"; }
    slurmd -f "$CONF" </dev/null >>"$DIR/log/slurmd.out" 2>&1 \
        || { tail -20 "$DIR/log/slurmd.log" "$DIR/log/slurmd.out" >&2; stop; die "slurmd did not start"; }
    local t0=$SECONDS state=""
    while [ $((SECONDS - t0)) -lt "$TIMEOUT" ]; do
        state=$(sinfo -h -N -o %T 2>/dev/null | head -1 || true)
        [ "$state" = idle ] && break
        sleep 1
    done
    if [ "$state" != idle ]; then
        sinfo -N -l >&2 || true
        tail -20 "$DIR/log/slurmctld.log" "$DIR/log/slurmd.log" >&2 || true
        stop
        die "the node did not become idle within ${TIMEOUT}s (last state: ${state:-none})"
    fi
    say "up: $(sinfo -h -o '%P %D node(s), %c CPUs, %m MB, %T') (config $CONF -> $DIR/etc/slurm.conf)"
}

stop() {
    # jobs first (so that no slurmstepd outlives slurmd), then slurmd, slurmctld, slurmdbd, its MariaDB, and
    # munged last (the others authenticate through it)
    local i
    if pid_of slurmctld >/dev/null; then
        if [ -n "$(squeue -h -o %i 2>/dev/null)" ]; then
            squeue -h -o %i | xargs -r scancel 2>/dev/null || true
            for i in $(seq 30); do [ -z "$(squeue -h -o %i -t PD,R,CG 2>/dev/null)" ] && break; sleep 1; done
        fi
    fi
    stop_one slurmd
    stop_one slurmctld
    stop_one slurmdbd
    stop_one mariadbd
    stop_one munged
    if [ -L "$CONF" ] && [ "$(readlink "$CONF")" = "$DIR/etc/slurm.conf" ]; then rm -f "$CONF"; fi
    if [ -L "$DBDCONF" ] && [ "$(readlink "$DBDCONF")" = "$DIR/etc/slurmdbd.conf" ]; then rm -f "$DBDCONF"; fi
    if [ -e "$DIR/.rockdyn-local-cluster" ]; then rm -rf "$DIR"; fi
    say "stopped; $DIR removed"
}

status() {
    local n
    for n in munged mariadbd slurmdbd slurmctld slurmd; do
        if p=$(pid_of $n); then echo "$n: running ($p)"; else echo "$n: not running"; fi
    done
    if pid_of slurmctld >/dev/null; then sinfo -N -l; squeue -t all; fi
}

[ "${2:-}" = --accounting ] && ACCOUNTING=1
case "${1:-}" in
    start) start ;;
    stop) stop ;;
    status) status ;;
    *) echo "usage: $0 start [--accounting]|stop|status   (DIR=\${ROCKDYN_SLURM_DIR:-/tmp/rockdyn-slurm})" >&2; exit 2 ;;
esac
