"""Workers die with their parent without pidfds too (macOS, Linux < 5.3, a container whose
seccomp profile refuses pidfd_open), even while the killed parent is a zombie nobody has
reaped yet: a forked worker's OS parent is the fork server, so PR_SET_PDEATHSIG does not
help, and a poll of the parent's pid (``os.kill(pid, 0)``) still finds a zombie alive."""

import signal
import subprocess
import sys

import psutil

from tests.diagrams.test_sweep_robustness import NEVER_ARRIVES, ROOT, wait_for, write_sweep

DRIVER = f'''
import os
import sys

del os.pidfd_open  # as where there are none; workers import this script too
sys.path.insert(0, {str(ROOT / "scripts")!r})
import ablate
from planning.cli import run_main

if __name__ == "__main__":
    run_main(ablate.main)
'''


def test_workers_die_with_a_parent_that_is_not_reaped_without_pidfds(tmp_path):
    driver = tmp_path / "drive.py"
    driver.write_text(DRIVER)
    sweep = write_sweep(tmp_path, seeds=[0, 1], overrides=NEVER_ARRIVES,
                        axes={"simulation_duration": [3000.0]})
    out = tmp_path / "out"
    process = subprocess.Popen([sys.executable, str(driver), str(sweep), "--out", str(out),
                                "--no-progress"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, cwd=ROOT)
    tree = []
    try:
        wait_for(lambda: len(list((out / ".workers").glob("*.run"))) == 2, 120, "two runs")
        tree = psutil.Process(process.pid).children(recursive=True)
        assert len(tree) >= 3  # two workers and the fork server (and the resource tracker)
        process.send_signal(signal.SIGKILL)  # and not reaped (no wait) while we watch
        wait_for(lambda: psutil.Process(process.pid).status() == psutil.STATUS_ZOMBIE, 10,
                 "the zombie")
        _, alive = psutil.wait_procs(tree, timeout=5)
        alive = [(p.pid, " ".join(p.cmdline())[-60:]) for p in alive]
    finally:
        for p in tree:
            try:
                p.kill()
            except psutil.NoSuchProcess:
                pass
        process.kill()
        process.communicate()
    assert not alive, alive
