#!/usr/bin/python3
"""Whole-process CPU time (user + system, from wait4's rusage, microseconds) of a command,
repeated: prints the median and the minimum in ms. The start-up measurement of bench/run:
  bench/tools/proc_cpu.py [-n N] -- CMD ARGS..."""
import os
import statistics
import sys

n = 21
args = sys.argv[1:]
if args[:1] == ["-n"]:
    n, args = int(args[1]), args[2:]
if args[:1] == ["--"]:
    args = args[1:]
times = []
for _ in range(n):
    pid = os.fork()
    if pid == 0:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, 1)
        os.execvp(args[0], args)
    _, status, ru = os.wait4(pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit("proc_cpu: %s failed" % " ".join(args))
    times.append(1e3 * (ru.ru_utime + ru.ru_stime))
print("%.2f %.2f" % (statistics.median(times), min(times)))
