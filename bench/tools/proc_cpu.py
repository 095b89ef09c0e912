#!/usr/bin/python3
"""Whole-process CPU time (user + system, from wait4's rusage, microseconds) of a command,
repeated: prints the median and the minimum in ms. The start-up measurement of bench/run:
  bench/tools/proc_cpu.py [-n N] -- CMD ARGS... [--and CMD ARGS...]...
With --and, the commands run in turn (the first, the second, ..., then the first again) and
each prints its own line: on a shared machine whose speed drifts over seconds, commands that
are compared (`jounce simulate` against `jounce version`) are then measured under the same
conditions rather than one batch after the other.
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
cmds = [[]]
for a in args:
    if a == "--and":
        cmds.append([])
    else:
        cmds[-1].append(a)
if any(not c for c in cmds):
    sys.exit("usage: proc_cpu.py [-n N] -- CMD ARGS... [--and CMD ARGS...]...")
null = os.open(os.devnull, os.O_WRONLY)
times = [[] for _ in cmds]
for _ in range(n):
    for c, t in zip(cmds, times):
        pid = os.posix_spawnp(c[0], c, os.environ, file_actions=[(os.POSIX_SPAWN_DUP2, null, 1)])
        _, status, ru = os.wait4(pid, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            sys.exit("proc_cpu: %s failed" % " ".join(c))
        t.append(1e3 * (ru.ru_utime + ru.ru_stime))
for t in times:
    print("%.2f %.2f" % (statistics.median(t), min(t)))
