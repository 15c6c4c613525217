#!/usr/bin/env bash
# A one-node SLURM cluster with accounting, for the tests of the SLURM profile (tests/test_slurm.py),
# from Debian's packages, on a Debian machine, as root. Idempotent.
#
#   bash tests/cluster/slurm-up.sh          bring it up (installs the packages if missing; ~1 min)
#   bash tests/cluster/slurm-up.sh stop     stop the daemons this script started, and only those
#   bash tests/cluster/slurm-up.sh status   say whether it is up
#
# Cluster "granular", partition "debug" (the default; every CPU and all but 1 GB of memory of
# this machine, as `slurmd -C` reports them), account "granular" with root in it. Accounting by
# slurmdbd on a MariaDB started here, so that `sacct` works. No systemd: each daemon is started
# in the foreground under nohup, its PID recorded in $STATE/pids; cgroups are not delegated
# here, so processes are tracked by linuxproc and tasks are not confined.
set -euo pipefail

STATE=${SLURM_UP_STATE:-/var/lib/granular-slurm}
CLUSTER=granular
PARTITION=debug
ACCOUNT=granular
DB_PASS=granular-slurmdbd
PIDS=$STATE/pids

say() { echo "slurm-up: $*" >&2; }

alive() {
    [ -f "$PIDS" ] || return 1
    local pid
    while read -r _ pid; do kill -0 "$pid" 2>/dev/null || return 1; done < "$PIDS"
}

stop() {
    [ -f "$PIDS" ] || { say "nothing recorded in $PIDS: nothing to stop"; return 0; }
    # the reverse order of starting: slurmd, slurmctld, slurmdbd, mariadb, munged
    tac "$PIDS" | while read -r name pid; do
        if kill -0 "$pid" 2>/dev/null; then
            kill "$pid"
            for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
            kill -0 "$pid" 2>/dev/null && kill -9 "$pid"
            say "stopped $name ($pid)"
        fi
    done
    rm -f "$PIDS"
}

start_daemon() {    # name, command...: start in the background, record the PID
    local name=$1; shift
    nohup "$@" > "$STATE/$name.out" 2>&1 &
    echo "$name $!" >> "$PIDS"
}

wait_for() {        # what, command...: retry for 60 s
    local what=$1; shift
    for _ in $(seq 120); do "$@" > /dev/null 2>&1 && return 0; sleep 0.5; done
    say "timed out waiting for $what"; return 1
}

install() {
    local missing=()
    for cmd in slurmctld slurmd slurmdbd sbatch munged mariadbd; do
        command -v "$cmd" > /dev/null || missing+=("$cmd")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    say "installing slurmctld slurmd slurm-client slurmdbd munge mariadb-server (missing: ${missing[*]})"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurmctld slurmd slurm-client slurmdbd munge \
        mariadb-server > "$STATE/apt.log" 2>&1 || { tail -20 "$STATE/apt.log" >&2; return 1; }
}

configure() {
    local host node_line mem
    host=$(hostname -s)
    getent hosts "$host" > /dev/null || echo "127.0.0.1 $host" >> /etc/hosts
    # the node as slurmd sees it, less 1 GB of memory for the daemons
    node_line=$(slurmd -C | head -n 1)
    mem=$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<< "$node_line")
    node_line=$(sed "s/RealMemory=[0-9]*/RealMemory=$((mem - 1024))/" <<< "$node_line")
    mkdir -p /etc/slurm /var/lib/slurm/slurmctld /var/lib/slurm/slurmd /var/log/slurm /run/munge /run/mysqld
    cat > /etc/slurm/slurm.conf <<EOF
# written by tests/cluster/slurm-up.sh
ClusterName=$CLUSTER
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MinJobAge=300
MailProg=/bin/true
StateSaveLocation=/var/lib/slurm/slurmctld
SlurmdSpoolDir=/var/lib/slurm/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
JobAcctGatherType=jobacct_gather/linux
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
AccountingStorageEnforce=associations
$node_line State=UNKNOWN
PartitionName=$PARTITION Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
    cat > /etc/slurm/slurmdbd.conf <<EOF
# written by tests/cluster/slurm-up.sh
AuthType=auth/munge
DbdHost=localhost
SlurmUser=root
StorageType=accounting_storage/mysql
StorageHost=localhost
StorageUser=slurm
StoragePass=$DB_PASS
StorageLoc=slurm_acct_db
LogFile=/var/log/slurm/slurmdbd.log
PidFile=/run/slurmdbd.pid
EOF
    chmod 600 /etc/slurm/slurmdbd.conf
    [ -s /etc/munge/munge.key ] || { dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2> /dev/null; }
    chown munge:munge /etc/munge/munge.key /run/munge
    chmod 400 /etc/munge/munge.key
    chown mysql:mysql /run/mysqld
}

up() {
    mkdir -p "$STATE"
    if alive; then say "already up (cluster $CLUSTER, partition $PARTITION)"; return 0; fi
    [ -f "$PIDS" ] && { say "some daemons of an earlier start died: restarting"; stop; }
    install
    configure
    start_daemon munged runuser -u munge -- /usr/sbin/munged --foreground
    wait_for munge munge -n
    start_daemon mariadb runuser -u mysql -- /usr/sbin/mariadbd --datadir=/var/lib/mysql \
        --socket=/run/mysqld/mysqld.sock --pid-file=/run/mysqld/mysqld.pid
    wait_for mariadb mariadb -e "select 1"
    mariadb -e "CREATE USER IF NOT EXISTS 'slurm'@'localhost' IDENTIFIED BY '$DB_PASS';
                GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost'; FLUSH PRIVILEGES;"
    start_daemon slurmdbd /usr/sbin/slurmdbd -D
    wait_for slurmdbd sacctmgr -n list cluster
    sacctmgr -i -Q add cluster "$CLUSTER" > /dev/null 2>&1 || true
    sacctmgr -i -Q add account "$ACCOUNT" cluster="$CLUSTER" description=tests organization=tests > /dev/null 2>&1 || true
    sacctmgr -i -Q add user root account="$ACCOUNT" cluster="$CLUSTER" > /dev/null 2>&1 || true
    sacctmgr -i -Q modify user root set defaultaccount="$ACCOUNT" > /dev/null 2>&1 || true
    start_daemon slurmctld /usr/sbin/slurmctld -D
    wait_for slurmctld scontrol ping
    start_daemon slurmd /usr/sbin/slurmd -D
    wait_for "the node to be idle" sh -c "sinfo -h -o %t | grep -qx idle"
    say "up: cluster $CLUSTER, partition $PARTITION, account $ACCOUNT ($(sinfo -h -o '%c CPUs, %m MB'))"
}

case "${1:-start}" in
    start) up ;;
    stop) stop ;;
    status) if alive; then say "up"; else say "down"; exit 1; fi ;;
    *) echo "usage: $0 [start|stop|status]" >&2; exit 2 ;;
esac
