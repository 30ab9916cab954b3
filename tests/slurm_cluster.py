"""A real one-node Slurm cluster for the tests: munged, slurmctld and slurmd from Debian's packages.

Everything lives in one temporary folder — munge key and socket, ``slurm.conf`` with free ports, state,
spool, pid and log files — so the machine's own ``/etc/munge`` and ``/etc/slurm`` are never touched
and nothing is left running: :class:`Cluster` starts the three daemons in the foreground and stops
them by pid (DESIGN §13). Accounting is off (no slurmdbd), so ``sacct`` fails and submitit warns
"Bypassing sacct error … status may be inaccurate"; it still reads each job's result from the submitit
folder.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import time
from pathlib import Path

DAEMONS = ("munged", "slurmctld", "slurmd")
TOOLS = ("sbatch", "squeue", "sinfo", "scancel")


def slurm_missing() -> str | None:
    """Why a cluster cannot start here, or None: a daemon or client missing, or not root (slurmd needs it)."""
    gone = [name for name in (*DAEMONS, *TOOLS) if shutil.which(name) is None
            and not Path("/usr/sbin", name).exists()]
    if gone:
        return f"{', '.join(gone)} not found (apt-get install slurm-wlm munge)"
    if os.geteuid() != 0:
        return "slurmd must run as root"
    return None


def executable(name: str) -> str:
    return shutil.which(name) or str(Path("/usr/sbin", name))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def node_line() -> str:
    """This machine as ``slurmd -C`` describes it (CPUs, sockets, cores, RealMemory), so the node is not drained."""
    out = subprocess.run([executable("slurmd"), "-C"], capture_output=True, text=True, check=True).stdout
    return out.splitlines()[0]


class Cluster:
    """munged, slurmctld and slurmd on this machine, one partition ``graspal`` holding its one node."""

    PARTITION = "graspal"

    def __init__(self, root: Path) -> None:
        self.root = root
        self.conf = root / "slurm.conf"
        self.env = {"SLURM_CONF": str(self.conf)}
        self.processes: list[subprocess.Popen] = []

    def write_config(self) -> None:
        r = self.root
        for sub in ("state", "spool", "munge"):
            (r / sub).mkdir(mode=0o700)
        key = r / "munge" / "munge.key"
        key.write_bytes(os.urandom(1024))
        key.chmod(0o400)
        line = node_line()
        host = line.split()[0].removeprefix("NodeName=")
        self.conf.write_text("\n".join([
            "ClusterName=graspal-test",
            f"SlurmctldHost={host}(127.0.0.1)",
            "SlurmUser=root",
            "AuthType=auth/munge",
            f"AuthInfo=socket={r / 'munge' / 'munge.socket'}",
            "CredType=cred/munge",
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "JobAcctGatherType=jobacct_gather/none",
            "AccountingStorageType=accounting_storage/none",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_Core",
            "MpiDefault=none",
            "ReturnToService=2",
            f"SlurmctldPort={free_port()}",
            f"SlurmdPort={free_port()}",
            f"StateSaveLocation={r / 'state'}",
            f"SlurmdSpoolDir={r / 'spool'}",
            f"SlurmctldPidFile={r / 'slurmctld.pid'}",
            f"SlurmdPidFile={r / 'slurmd.pid'}",
            f"SlurmctldLogFile={r / 'slurmctld.log'}",
            f"SlurmdLogFile={r / 'slurmd.log'}",
            f"{line} NodeAddr=127.0.0.1 State=UNKNOWN",
            f"PartitionName={self.PARTITION} Nodes={host} Default=YES MaxTime=INFINITE State=UP",
            "",
        ]))

    def start(self, timeout: float = 60) -> None:
        """Start the three daemons and wait until ``sinfo`` shows the node idle; stop them on failure."""
        self.write_config()
        m = self.root / "munge"
        env = {**os.environ, **self.env}
        commands = [
            [executable("munged"), "--foreground", "--force", f"--socket={m / 'munge.socket'}",
             f"--key-file={m / 'munge.key'}", f"--pid-file={m / 'munged.pid'}", f"--log-file={m / 'munged.log'}",
             f"--seed-file={m / 'munged.seed'}"],
            [executable("slurmctld"), "-D", "-f", str(self.conf)],
            [executable("slurmd"), "-D", "-f", str(self.conf)],
        ]
        try:
            for command in commands:
                log = (self.root / f"{Path(command[0]).name}.out").open("w")
                self.processes.append(subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT))
                if command[0].endswith("munged"):
                    self._wait(lambda: (m / "munge.socket").exists(), timeout, "munged's socket")
            self._wait(lambda: self.state() == "idle", timeout, "sinfo to show the node idle")
        except BaseException:
            self.stop()
            raise

    def state(self) -> str:
        """The node's state as ``sinfo`` shows it ("idle", "mixed", "allocated", …)."""
        return self._client("sinfo", "-h", "-N", "-o", "%T")

    def _client(self, *command: str) -> str:
        out = subprocess.run([executable(command[0]), *command[1:]], env={**os.environ, **self.env},
                             capture_output=True, text=True, timeout=30)
        return out.stdout.strip()

    def drain(self, timeout: float = 60) -> None:
        """Wait until no job is queued or running and every job step has left slurmd's spool.

        A submitit sweep returns once each job's result file is written, which can be before Slurm has
        seen the job's steps exit."""
        spool = self.root / "spool"
        self._wait(lambda: not self._client("squeue", "-h") and not any(p.is_socket() for p in spool.iterdir()),
                   timeout, "end of the last job")

    def _wait(self, ready, timeout: float, what: str) -> None:
        end = time.monotonic() + timeout
        while not ready():
            dead = [p.args[0] for p in self.processes if p.poll() is not None]
            if dead or time.monotonic() > end:
                raise RuntimeError(f"Slurm test cluster: no {what} after {timeout:.0f} s"
                                   f"{' (' + ', '.join(dead) + ' exited)' if dead else ''}; logs in {self.root}")
            time.sleep(0.5)

    def stop(self) -> None:
        """Cancel what is left of the jobs, let their steps exit, then stop the daemons by pid, last first."""
        if len(self.processes) == len(DAEMONS) and all(p.poll() is None for p in self.processes):
            self._client("scancel", f"--partition={self.PARTITION}")
            try:
                self.drain()
            except RuntimeError:
                pass  # stop the daemons anyway; their logs in self.root say what was left
        for process in reversed(self.processes):
            if process.poll() is None:
                process.terminate()
                try:
                    process.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()
        self.processes.clear()

    def __enter__(self) -> "Cluster":
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()
