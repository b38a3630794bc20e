"""A real single-node SLURM cluster on this machine, for the tests: Debian's slurmctld, slurmd and slurmdbd
(job accounting, which `sacct` and so snakemake-executor-plugin-slurm need), MUNGE and MariaDB.

Everything lives in one temporary folder: keys, sockets, configuration (generated for localhost from the
node's real CPUs and memory, as `slurmd -C` reports them), state, spool, logs and the accounting database.
The daemons run in the foreground as children of the test, on free TCP ports of 127.0.0.1 and a private
MUNGE socket, so nothing collides with a system installation. `running_cluster()` stops every daemon it
started, also when the test fails, and removes the folder. The packages: tests/support/slurm/setup.sh.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest

SBIN = ("/usr/sbin", "/sbin")
DAEMONS = ("munged", "mariadbd", "mariadb-install-db", "slurmdbd", "slurmctld", "slurmd")
CLIENTS = ("sbatch", "sacct", "sacctmgr", "scontrol", "sinfo", "squeue", "scancel", "srun")
CLUSTER = "lerojdtest"
ACCOUNT = "lerojd"
PARTITION = "cpu"  # every CPU of this machine
GPU_PARTITION = "gpu"  # the same node, with its one GPU: the profile's partition of trainings and predictions
DB_PASSWORD = "lerojd-test"  # a throwaway database that only listens on 127.0.0.1 for the test's lifetime


def which(name: str) -> str | None:
    return shutil.which(name, path=os.pathsep.join([os.environ.get("PATH", ""), *SBIN]))


def missing_programs() -> list[str]:
    return [name for name in DAEMONS + CLIENTS if which(name) is None]


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def node_line(hostname: str) -> str:
    """`NodeName=... CPUs=... RealMemory=...` of this machine, from `slurmd -C` (its own hardware probe)."""
    out = subprocess.run([which("slurmd"), "-C"], capture_output=True, text=True, check=True).stdout
    fields = dict(item.split("=", 1) for item in out.split()[0:] if "=" in item and not item.startswith("UpTime"))
    keys = ("CPUs", "Boards", "SocketsPerBoard", "CoresPerSocket", "ThreadsPerCore", "RealMemory")
    return f"NodeName={hostname} NodeAddr=127.0.0.1 " + " ".join(f"{k}={fields[k]}" for k in keys) + " State=UNKNOWN"


def listening_addresses(pid: int) -> set[tuple[str, int]]:
    """(address, port) of every TCP socket that process `pid` listens on, from /proc (as `ss -ltnp` shows)."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        with contextlib.suppress(OSError):
            target = os.readlink(fd)
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    out = set()
    for table, width in (("tcp", 8), ("tcp6", 32)):
        for line in Path(f"/proc/net/{table}").read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A" and fields[9] in inodes:  # state LISTEN, this process' socket
                address, port = fields[1].split(":")
                out.add((_proc_net_address(address, width), int(port, 16)))
    return out


def _proc_net_address(hex_address: str, width: int) -> str:
    """/proc/net/tcp{,6}'s hex address (32-bit words in host byte order) -> dotted or IPv6 text."""
    raw = b"".join(int(hex_address[i:i + 8], 16).to_bytes(4, "little") for i in range(0, width, 8))
    return socket.inet_ntop(socket.AF_INET if width == 8 else socket.AF_INET6, raw)


def wait_until(what: str, check, timeout_s: float, logs: list[Path]) -> None:
    """Poll `check()` until true; on timeout fail with the daemons' log tails."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if check():
            return
        time.sleep(0.25)
    tails = "\n".join(f"--- {p}\n{p.read_text(errors='replace')[-2000:]}" for p in logs if p.exists())
    raise RuntimeError(f"SLURM test cluster: {what} did not come up in {timeout_s:.0f} s\n{tails}")


@dataclass
class SlurmCluster:
    """The running cluster: `env` points the SLURM client tools (and Snakemake's plugin) at it."""

    root: Path
    hostname: str
    env: dict[str, str]
    partition: str = PARTITION
    daemons: list[tuple[str, subprocess.Popen]] = field(default_factory=list)

    def run(self, *cmd: str, check: bool = True) -> subprocess.CompletedProcess:
        return subprocess.run([which(cmd[0]) or cmd[0], *cmd[1:]], capture_output=True, text=True, env=self.env,
                              check=check, timeout=60)

    def ok(self, *cmd: str) -> bool:
        try:
            return self.run(*cmd, check=False).returncode == 0
        except subprocess.TimeoutExpired:
            return False

    def start(self, name: str, *cmd: str) -> None:
        log = open(self.root / "log" / f"{name}.out", "ab")  # noqa: SIM115 (closed by the process' exit)
        proc = subprocess.Popen([which(cmd[0]), *cmd[1:]], stdout=log, stderr=subprocess.STDOUT, env=self.env,
                                start_new_session=True, preexec_fn=_end_with_parent)
        log.close()
        self.daemons.append((name, proc))
        time.sleep(0.2)
        if proc.poll() is not None:
            out = (self.root / "log" / f"{name}.out").read_text(errors="replace")
            raise RuntimeError(f"SLURM test cluster: {name} exited at once ({proc.returncode}):\n{out[-2000:]}")

    def logs(self) -> list[Path]:
        return sorted((self.root / "log").iterdir())

    def node_state(self) -> str:
        """The node's state (sinfo lists it once per partition)."""
        result = self.run("sinfo", "-h", "-N", "-o", "%T", check=False)
        return " ".join(sorted(set(result.stdout.split())))

    def stop(self) -> None:
        """Cancel the cluster's jobs, wait for their steps to end, then stop the daemons, newest first."""
        if any(name == "slurmctld" and proc.poll() is None for name, proc in self.daemons):
            with contextlib.suppress(Exception):
                self.run("scancel", "--full", "--user", "root", check=False)
                deadline = time.monotonic() + 30
                while time.monotonic() < deadline and self.run("squeue", "-h", check=False).stdout.strip():
                    time.sleep(0.5)
        for _name, proc in reversed(self.daemons):
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
                try:
                    proc.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait(timeout=10)
        self.daemons.clear()


def _end_with_parent() -> None:
    """In a daemon before it execs: the kernel sends it SIGTERM when the test process ends, even by SIGKILL
    (prctl PR_SET_PDEATHSIG), so no daemon outlives a test that could not stop it."""
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG)")


PR_SET_PDEATHSIG = 1  # linux/prctl.h


@contextlib.contextmanager
def stop_on_signals() -> Iterator[None]:
    """SIGTERM (a CI timeout, `kill`) and SIGHUP (a closed terminal) raise KeyboardInterrupt in the test, as
    Ctrl-C does, so that running_cluster() stops the daemons and removes its folder; by default either signal
    ends Python at once, with no `finally` run. Further ones are ignored while the cluster stops."""
    def interrupt(signum, _frame):
        for sig in SIGNALS:
            signal.signal(sig, signal.SIG_IGN)
        raise KeyboardInterrupt(f"signal {signal.Signals(signum).name}")

    previous = {sig: signal.signal(sig, interrupt) for sig in SIGNALS}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


SIGNALS = (signal.SIGTERM, signal.SIGHUP)


def stand_in_gpu(root: Path) -> Path:
    """The node's GPU for SLURM's gres: a device file name SLURM parses (nvidia0: device 0) on /dev/null, a
    character device every machine has. Jobs see the allocation (CUDA_VISIBLE_DEVICES, SLURM_JOB_GPUS); with
    no NVIDIA driver torch still finds no CUDA and trains on the CPU."""
    device = root / "dev/nvidia0"
    device.parent.mkdir(exist_ok=True)
    device.symlink_to("/dev/null")
    return device


def write_configs(root: Path, hostname: str, ports: dict[str, int]) -> Path:
    munge_socket = root / "munge/munge.socket"
    auth = f"AuthType=auth/munge\nAuthInfo=socket={munge_socket}\n"
    # Every daemon binds 127.0.0.1 (its SlurmctldHost, NodeAddr, DbdAddr), not every address of the machine:
    # NoCtldInAddrAny for slurmctld, NoInAddrAny for slurmd, slurmdbd and the client tools (slurm.conf(5)).
    loopback = "CommunicationParameters=NoCtldInAddrAny,NoInAddrAny\n"
    (root / "etc/gres.conf").write_text(f"NodeName={hostname} Name=gpu File={stand_in_gpu(root)}\n")
    conf = root / "etc/slurm.conf"
    conf.write_text(
        f"ClusterName={CLUSTER}\nSlurmctldHost={hostname}(127.0.0.1)\n{auth}{loopback}"
        f"SlurmUser=root\nSlurmdUser=root\nSlurmctldPort={ports['slurmctld']}\nSlurmdPort={ports['slurmd']}\n"
        f"StateSaveLocation={root}/state\nSlurmdSpoolDir={root}/spool\n"
        f"SlurmctldPidFile={root}/run/slurmctld.pid\nSlurmdPidFile={root}/run/slurmd.pid\n"
        f"SlurmctldLogFile={root}/log/slurmctld.log\nSlurmdLogFile={root}/log/slurmd.log\n"
        # no cgroups in a container: track processes by parent id, bind no tasks
        "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nJobAcctGatherType=jobacct_gather/none\n"
        "MpiDefault=none\nSwitchType=switch/none\nReturnToService=2\nMailProg=/bin/true\n"
        "SelectType=select/cons_tres\nSelectTypeParameters=CR_Core_Memory\n"
        "SchedulerType=sched/backfill\nSlurmctldTimeout=30\nSlurmdTimeout=30\nMinJobAge=300\n"
        f"AccountingStorageType=accounting_storage/slurmdbd\nAccountingStorageHost=127.0.0.1\n"
        f"AccountingStoragePort={ports['slurmdbd']}\nAccountingStoragePass={munge_socket}\n"  # its MUNGE socket
        "AccountingStorageTRES=gres/gpu\nJobCompType=jobcomp/none\nGresTypes=gpu\n"
        f"{node_line(hostname)} Gres=gpu:1\n"
        f"PartitionName={PARTITION} Nodes={hostname} Default=YES MaxTime=INFINITE State=UP\n"
        f"PartitionName={GPU_PARTITION} Nodes={hostname} MaxTime=INFINITE State=UP\n"
    )
    dbd = root / "etc/slurmdbd.conf"
    dbd.write_text(
        f"{auth}{loopback}DbdHost=localhost\nDbdAddr=127.0.0.1\nDbdPort={ports['slurmdbd']}\nSlurmUser=root\n"
        f"LogFile={root}/log/slurmdbd.log\nPidFile={root}/run/slurmdbd.pid\n"
        f"StorageType=accounting_storage/mysql\nStorageHost=127.0.0.1\nStoragePort={ports['mariadb']}\n"
        f"StorageUser=slurm\nStoragePass={DB_PASSWORD}\nStorageLoc=slurm_acct_db\n"
    )
    dbd.chmod(0o600)  # slurmdbd refuses a config others can read (it holds the database password)
    return conf


@contextlib.contextmanager
def running_cluster() -> Iterator[SlurmCluster]:
    """Start the cluster in a fresh temporary folder; stop it and remove the folder on exit."""
    missing = missing_programs()
    if missing:
        raise RuntimeError(f"SLURM test cluster: {', '.join(missing)} not installed; "
                           "run: bash tests/support/slurm/setup.sh")
    root = Path(tempfile.mkdtemp(prefix="lerojd-slurm-"))
    for sub in ("etc", "munge", "db", "state", "spool", "log", "run", "tmp"):
        (root / sub).mkdir()
    root.chmod(0o755)  # munged checks that the folders above its socket are not writable by others
    hostname = socket.gethostname().split(".")[0]
    ports = {name: free_port() for name in ("slurmctld", "slurmd", "slurmdbd", "mariadb")}
    conf = write_configs(root, hostname, ports)
    env = dict(os.environ, SLURM_CONF=str(conf), PATH=os.pathsep.join([os.environ.get("PATH", ""), *SBIN]))
    for var in [v for v in env if v.startswith("SLURM_") and v != "SLURM_CONF"]:
        del env[var]  # a test started inside a SLURM job must not talk to that job's cluster
    cluster = SlurmCluster(root=root, hostname=hostname, env=env)
    with stop_on_signals(), _stopped(cluster):
        start_munge(cluster)
        start_database(cluster, ports["mariadb"])
        cluster.start("slurmdbd", "slurmdbd", "-D")
        wait_until("slurmdbd", lambda: cluster.ok("sacctmgr", "-n", "show", "cluster"), 60, cluster.logs())
        for cmd in (("add", "cluster", CLUSTER), ("add", "account", ACCOUNT, f"cluster={CLUSTER}"),
                    ("add", "user", "root", f"account={ACCOUNT}", f"cluster={CLUSTER}")):
            cluster.run("sacctmgr", "-i", *cmd)
        cluster.start("slurmctld", "slurmctld", "-D", "-i")
        wait_until("slurmctld", lambda: cluster.ok("scontrol", "ping"), 60, cluster.logs())
        # Jobs are slurmd's descendants. snakemake-executor-plugin-slurm-jobstep (0.6.1) drops SLURM_CONF from
        # the environment of the `srun` it runs inside each job, so that srun reads /etc/slurm/slurm.conf, as
        # on a real cluster: slurmd runs in a private mount namespace where /etc/slurm is this cluster's
        # etc/ (a bind mount that nobody else sees and that ends with slurmd).
        cluster.start("slurmd", "unshare", "--mount", "--propagation", "private", "--", "sh", "-c",
                      f'mount --bind "{root}/etc" /etc/slurm && exec "{which("slurmd")}" -D')
        wait_until("slurmd (node idle)", lambda: cluster.node_state() in ("idle", "mixed"), 90, cluster.logs())
        yield cluster


@contextlib.contextmanager
def _stopped(cluster: SlurmCluster) -> Iterator[None]:
    """On leaving, however it is left: stop every daemon and remove the cluster's folder."""
    try:
        yield
    finally:
        try:
            cluster.stop()
        finally:
            shutil.rmtree(cluster.root, ignore_errors=True)


def start_munge(cluster: SlurmCluster) -> None:
    munge = cluster.root / "munge"
    key = munge / "munge.key"
    subprocess.run([which("mungekey"), "--create", f"--keyfile={key}"], check=True, capture_output=True)
    key.chmod(0o600)
    munge.chmod(0o711)  # clients reach the socket; only root lists the folder
    cluster.start("munged", "munged", "--foreground", "--force", f"--socket={munge}/munge.socket",
                  f"--key-file={key}", f"--pid-file={munge}/munged.pid", f"--log-file={cluster.root}/log/munged.log",
                  f"--seed-file={munge}/munged.seed")
    wait_until("munged", lambda: (munge / "munge.socket").exists(), 30, cluster.logs())


def start_database(cluster: SlurmCluster, port: int) -> None:
    db, root = cluster.root / "db", cluster.root
    sock = root / "run/mariadb.sock"
    subprocess.run([which("mariadb-install-db"), "--no-defaults", f"--datadir={db}", "--user=root",
                    "--auth-root-authentication-method=socket", "--skip-test-db"],
                   check=True, capture_output=True, env=cluster.env)
    cluster.start("mariadbd", "mariadbd", "--no-defaults", f"--datadir={db}", "--user=root", f"--socket={sock}",
                  f"--port={port}", "--bind-address=127.0.0.1", f"--pid-file={root}/run/mariadb.pid",
                  f"--tmpdir={root}/tmp", f"--log-error={root}/log/mariadb.log", "--skip-log-bin",
                  "--innodb-buffer-pool-size=64M")
    client = [which("mariadb"), "--no-defaults", f"--socket={sock}", "-u", "root"]
    wait_until("mariadbd", lambda: subprocess.run([*client, "-e", "SELECT 1"], capture_output=True).returncode == 0,
               60, cluster.logs())
    grants = "".join(f"CREATE USER 'slurm'@'{host}' IDENTIFIED BY '{DB_PASSWORD}'; "
                     f"GRANT ALL ON slurm_acct_db.* TO 'slurm'@'{host}'; " for host in ("127.0.0.1", "localhost"))
    subprocess.run([*client, "-e", grants], check=True, capture_output=True)


@pytest.fixture(scope="module")
def slurm_cluster() -> Iterator[SlurmCluster]:
    missing = missing_programs()
    if missing:
        pytest.fail(f"SLURM, MUNGE or MariaDB missing ({', '.join(missing)}): run `bash tests/support/slurm/setup.sh` "
                    "(make test does)")
    with running_cluster() as cluster:
        yield cluster
