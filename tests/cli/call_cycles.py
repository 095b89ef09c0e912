#!/usr/bin/python3
"""No two files of cli/ call each other, directly or round a circle (issue 12, item 4).

Usage: call_cycles.py OBJECT.o ...  (the objects of the jounce program). Reads the symbols
each object defines and uses (nm), builds the graph "file A calls a function defined in file
B", and fails naming every strongly connected set of more than one file.
"""
import os
import subprocess
import sys

objs = [o for o in sys.argv[1:] if o.endswith(".o")]
if not objs:
    sys.exit("call_cycles.py: no object files given")
defs, uses = {}, {}
for o in objs:
    name = os.path.basename(o)[: -len(".o")]
    out = subprocess.run(["nm", o], capture_output=True, text=True, check=True).stdout
    uses[name] = set()
    for line in out.splitlines():
        p = line.split()
        if len(p) == 3 and p[1] in "TDRB":
            defs[p[2]] = name
        elif len(p) == 2 and p[0] == "U":
            uses[name].add(p[1])
graph = {f: sorted({defs[s] for s in u if s in defs and defs[s] != f}) for f, u in uses.items()}

# Tarjan's strongly connected components
index, low, stack, on, found = {}, {}, [], set(), []
sys.setrecursionlimit(10000)


def visit(v):
    index[v] = low[v] = len(index)
    stack.append(v)
    on.add(v)
    for w in graph[v]:
        if w not in index:
            visit(w)
            low[v] = min(low[v], low[w])
        elif w in on:
            low[v] = min(low[v], index[w])
    if low[v] == index[v]:
        comp = []
        while True:
            w = stack.pop()
            on.discard(w)
            comp.append(w)
            if w == v:
                break
        if len(comp) > 1:
            found.append(sorted(comp))


for v in sorted(graph):
    if v not in index:
        visit(v)
for comp in found:
    print("FAIL: files that call each other in a circle: " + ", ".join(comp))
edges = sum(len(v) for v in graph.values())
print(f"{len(graph)} files, {edges} calls between files, {len(found)} circles")
sys.exit(1 if found else 0)
