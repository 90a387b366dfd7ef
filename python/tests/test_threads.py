"""Planning releases the GIL (two Python threads plan in parallel) and Ctrl-C stops a long solve."""
import os
import signal
import subprocess
import sys
import threading
import time

import ompl_mav

PLAN_TIME = 0.3  # s: each plan runs for this fixed wall time, whatever the machine's load


def plan_once(world):
    result = ompl_mav.plan(world, planner="AdaptiveRRTstar", time=PLAN_TIME, objective="length")
    assert result.time >= PLAN_TIME  # it planned for the whole time (found or not)


def test_two_threads_plan_in_parallel(forest):
    plan_once(forest)  # builds the world's collision checker once
    t0 = time.monotonic()
    plan_once(forest)
    plan_once(forest)
    sequential = time.monotonic() - t0
    threads = [threading.Thread(target=plan_once, args=(forest,)) for _ in range(2)]
    t0 = time.monotonic()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    parallel = time.monotonic() - t0
    assert sequential >= 2 * PLAN_TIME
    assert parallel < 0.8 * sequential, f"parallel {parallel:.3f} s, sequential {sequential:.3f} s"


CHILD = """
import sys, ompl_mav
world = ompl_mav.World.generate("forest", seed=1, resolution=0.2)
print("planning", flush=True)
ompl_mav.plan(world, planner="AdaptiveRRTstar", time=60.0, objective="length")
print("not interrupted", flush=True)
"""


def test_ctrl_c_interrupts_a_long_solve():
    child = subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=os.environ.copy())
    assert child.stdout.readline().strip() == "planning"
    time.sleep(0.5)
    t0 = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=30)
    assert time.monotonic() - t0 < 30
    assert child.returncode != 0 and "KeyboardInterrupt" in err, err
    assert "not interrupted" not in out
