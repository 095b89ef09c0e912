#!/usr/bin/python3
"""Whole-process CPU time (user + system, from wait4's rusage, microseconds) of a command,
repeated: prints the median and the minimum in ms. The start-up measurement of bench/run:
  bench/tools/proc_cpu.py [-n N] -- CMD ARGS...
The child is started by posix_spawn (glibc: clone with CLONE_VM | CLONE_VFORK), not by
os.fork: a forked child would be charged with this interpreter's address space (the copy of
its page tables, the copy-on-write faults before exec, the tear-down at exec) whatever the
command: /bin/true measured 10.8 ms forked, 4.6 ms spawned (2 loaded cores, bench/README.md)."""
import os
import statistics
import sys

n = 21
args = sys.argv[1:]
if args[:1] == ["-n"]:
    n, args = int(args[1]), args[2:]
if args[:1] == ["--"]:
    args = args[1:]
null = os.open(os.devnull, os.O_WRONLY)
times = []
for _ in range(n):
    pid = os.posix_spawnp(args[0], args, os.environ, file_actions=[(os.POSIX_SPAWN_DUP2, null, 1)])
    _, status, ru = os.wait4(pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit("proc_cpu: %s failed" % " ".join(args))
    times.append(1e3 * (ru.ru_utime + ru.ru_stime))
print("%.2f %.2f" % (statistics.median(times), min(times)))
