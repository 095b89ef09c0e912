#!/usr/bin/python3
"""The benchmark's report: reads bench/results/<case>.csv (jn_bench's rows, the peers' rows)
and bench/results/references.csv, writes bench/results/summary.md (the headline numbers, the
references, the restart policies, one table per case) and the gnuplot data and scripts of
the work-precision figures (error against wall time, log-log, one line per integrator) and
of the chain scaling figure into bench/results/fig/. Standard library only."""
import argparse
import csv
import datetime
import glob
import math
import os
import platform
import subprocess

DEFAULT = "auto"  # the library's default integrator (jn_sim_opts_default)
ROOTFINDING = [
    "auto",
    "dop853",
    "cvode-bdf-klu",
    "cvode-bdf-dense",
    "cvode-adams",
    "arkode-erk",
    "arkode-erk8",
    "arkode-dirk",
]
NAIVE = ["cvode-bdf-noroot", "rk4-fixed"]


def num(s):
    try:
        return float(s)
    except (TypeError, ValueError):
        return float("nan")


def fin(x):
    return isinstance(x, float) and math.isfinite(x)


def load(results):
    rows = []
    for path in sorted(glob.glob(os.path.join(results, "*.csv"))):
        if os.path.basename(path) == "references.csv":
            continue
        with open(path) as f:
            for r in csv.DictReader(f):
                if not r.get("case") or r["case"] == "case":
                    continue
                for k in ("rtol", "h", "wall_s", "wall_min_s", "state_err", "event_err", "t_end",
                          "cpu_s"):
                    r[k] = num(r.get(k))
                for k in ("steps", "rhs_evals", "jac_evals", "events", "missed", "spurious",
                          "peak_rss_kb", "n_states", "n_guards", "restarts"):
                    v = num(r.get(k))
                    r[k] = int(v) if fin(v) else None
                rows.append(r)
    return rows


def tm(r):
    """The run's time: the median CPU time of the run's thread when measured (other processes
    on the machine do not inflate it; on an idle machine it equals the wall time), else the
    median wall time."""
    return r["cpu_s"] if fin(r.get("cpu_s")) and r["cpu_s"] > 0 else r["wall_s"]


def ok(r):
    return r["status"] == "ok" and fin(tm(r)) and fin(r["state_err"])


def main_row(r):
    """A row of the main ladder: jounce with its default restart policy (auto), or a peer."""
    return r["restart"] == "auto" or not r["integrator"].split("[")[0] in ROOTFINDING + NAIVE


def curve(rows, case, integ):
    pts = [(tm(r), r["state_err"], r["rtol"]) for r in rows
           if r["case"] == case and r["integrator"] == integ and main_row(r) and ok(r)
           and r["state_err"] > 0]
    return sorted(pts)


def front(pts):
    """The points no other point beats in both time and error, by increasing time."""
    out, best = [], float("inf")
    for t, e, tol in sorted(pts):
        if e < best:
            out.append((t, e, tol))
            best = e
    return out


def time_at(pts, e):
    """Wall time to reach state error e on the Pareto front, log-log interpolated; None when
    the curve does not reach e; the first point's time when it is already below e."""
    f = front(pts)
    if not f or f[-1][1] > e:
        return None
    if f[0][1] <= e:
        return f[0][0]
    for (t0, e0, _), (t1, e1, _) in zip(f, f[1:]):
        if e1 <= e <= e0:
            w = (math.log(e) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(t0) + w * (math.log(t1) - math.log(t0)))
    return None


def fmt(x, digits=3):
    if x is None or not fin(float(x)):
        return "—"
    x = float(x)
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e5:
        return f"{x:.{digits}g}"
    return f"{x:.{digits - 1}e}"


def ms(x):
    return "—" if x is None or not fin(x) else (f"{1e3 * x:.3g}")


def slope(xs, ys):
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    n = len(lx)
    mx, my = sum(lx) / n, sum(ly) / n
    sxx = sum((a - mx) ** 2 for a in lx)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx if sxx > 0 else float("nan")


def machine():
    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def gp_curves(results, case, series, title):
    """Writes fig/<case>.dat (one block per series) and fig/<case>.gp."""
    fig = os.path.join(results, "fig")
    dat = os.path.join(fig, f"{case}.dat")
    names = []
    with open(dat, "w") as f:
        for name, pts in series:
            if not pts:
                continue
            f.write(f"# {name}\n\"{name}\"\n")
            for t, e, tol in sorted(pts, key=lambda p: p[2], reverse=True):
                f.write(f"{t:.6g} {e:.6g} {tol:.3g}\n")
            f.write("\n\n")
            names.append(name)
    if not names or max(len(p) for _, p in series) < 2:
        return None
    with open(os.path.join(fig, f"{case}.gp"), "w") as f:
        f.write(f"""# work-precision of {case}: written by bench/summary.py, run by bench/run
set terminal pngcairo size 900,620 font ",10"
set output "{case}.png"
set title "{title}"
set logscale xy
set format x "10^{{%L}}"
set format y "10^{{%L}}"
set xlabel "time per run (s): median CPU time of the run (the wall time on an idle machine)"
set ylabel "max-norm relative state error on the grid"
set key outside right top
set grid
plot for [i=0:{len(names) - 1}] "{case}.dat" index i using 1:2 with linespoints pt (i % 13 + 1) title columnheader(1)
""")
    return f"fig/{case}.png"


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.reader(f))


def explicit_section(w, rows, R, case):
    """Issue 13: auto against the hand-written DOP853 loop and the fastest SciPy set-up at
    equal error, missed switches per peer, start-up, and where the instructions go."""
    w("## The default `auto` against the hand-written explicit loop and the peers\n")
    auto, plain = curve(rows, case, "auto"), curve(rows, case, "plain-dop853")
    scipy = sorted({r["integrator"] for r in rows if r["integrator"].startswith("scipy-")})
    w(f"**At equal achieved error** ({case}, 5 s, CPU time, log-log interpolation on each "
      "Pareto front). Targets: auto at least 100x faster than the fastest SciPy set-up and "
      "within 2x of the hand-written loop.\n")
    w("| state error | auto | hand-written DOP853 loop | auto / loop | fastest SciPy | its time "
      "| SciPy / auto |")
    w("|---|---|---|---|---|---|---|")
    for e in (1e-6, 1e-8, 1e-10, 1e-11):
        ta, tp = time_at(auto, e), time_at(plain, e)
        sp = [(time_at(curve(rows, case, m), e), m) for m in scipy]
        sp = [x for x in sp if x[0] is not None]
        st, sm = min(sp) if sp else (None, "— (does not reach it)")
        w(f"| {e:.0e} | {ms(ta)} ms | {ms(tp)} ms | "
          f"{'**%.2f**' % (ta / tp) if ta and tp else '—'} | {sm} | {ms(st)} ms | "
          f"{'**%.0fx**' % (st / ta) if st and ta else '—'} |")
    w("")
    w("**At equal tolerance**, auto (jounce's DOP853 behind the simulator) and the loop:\n")
    w("| rtol | auto steps | RHS | time | error | loop steps | RHS | time | error | ratio |")
    w("|---|---|---|---|---|---|---|---|---|---|")
    for tol in sorted({r["rtol"] for r in rows if r["case"] == case and
                       r["integrator"] == "plain-dop853" and ok(r)}, reverse=True):
        a = [r for r in rows if r["case"] == case and r["integrator"] == "auto" and main_row(r)
             and r["rtol"] == tol and ok(r)]
        p = [r for r in rows if r["case"] == case and r["integrator"] == "plain-dop853" and
             r["rtol"] == tol and ok(r)]
        if a and p:
            a, p = a[0], p[0]
            w(f"| {tol:.0e} | {a['steps']} | {a['rhs_evals']} | {ms(tm(a))} ms | "
              f"{fmt(a['state_err'])} | {p['steps']} | {p['rhs_evals']} | {ms(tm(p))} ms | "
              f"{fmt(p['state_err'])} | **{tm(a) / tm(p):.2f}** |")
    w("")
    w(f"**Switches per method** ({case}: 68 guard crossings at 34 instants in the reference): "
      "missed and spurious crossings, and the largest event-time error of the matched ones.\n")
    w("| method | rtol | crossings | missed | spurious | event error |")
    w("|---|---|---|---|---|---|")
    for m in ["auto", "plain-dop853"] + scipy + ["octave-ode45"]:
        for r in sorted((r for r in rows if r["case"] == case and r["integrator"] == m and
                         main_row(r) and r["status"] == "ok"), key=lambda r: -r["rtol"]):
            w(f"| {m} | {r['rtol']:.0e} | {r['events']} | {r['missed']} | {r['spurious']} | "
              f"{fmt(r['event_err'])} s |")
    w("")
    st = read_csv(os.path.join(R, "startup.csv"))
    if len(st) > 1:
        w("**Start-up**: whole processes, median CPU time (user + system, wait4) of repeated "
          "runs (`bench/tools/proc_cpu.py`; the three jounce processes 41 times in turn, so "
          "that they are compared under the same machine state, the SciPy ones 5 times); the "
          "simulate process runs the case above with a 1000-interval grid written to a file.\n")
        w("| process | median | min | instructions (callgrind, loader included) |")
        w("|---|---|---|---|")
        t = {}
        for what, med, lo, *ins in st[1:]:
            t[what] = float(med)
            n = f"{int(ins[0]):,}" if ins and ins[0] else "-"
            w(f"| {what} | {float(med):.1f} ms | {float(lo):.1f} ms | {n} |")
        sim, ver = t.get("jounce simulate (auto)"), t.get("jounce version")
        py = [v for k, v in t.items() if k.startswith("python3")]
        if sim and ver:
            w(f"\n`jounce simulate` / `jounce version`: **{sim / ver:.2f}** (target: within 2)" +
              (f"; the fastest SciPy whole process / `jounce simulate`: **{min(py) / sim:.0f}x** "
               "(target: at least 40)." if py else "."))
        w("")
    pr = read_csv(os.path.join(R, "profile.csv"))
    if pr:
        runs = []
        for what, tol, layer, ins, share in pr:
            if (what, tol) not in runs:
                runs.append((what, tol))
        w(f"**Where the instructions go** (callgrind, {case}, warm-up and three runs, self cost "
          "of each function grouped by the layer it belongs to):\n")
        w("| layer | " + " | ".join(f"{a} rtol {b}" for a, b in runs) + " |")
        w("|---|" + "---|" * len(runs))
        layers = []
        for row in pr:
            if row[2] not in layers:
                layers.append(row[2])
        for layer in layers:
            cells = []
            for what, tol in runs:
                v = [x for x in pr if x[0] == what and x[1] == tol and x[2] == layer]
                cells.append(f"{float(v[0][3]):.3g} ({100 * float(v[0][4]):.1f}%)" if v else "—")
            w(f"| {layer} | " + " | ".join(cells) + " |")
        tot = [sum(float(x[3]) for x in pr if x[0] == a and x[1] == b) for a, b in runs]
        w("| total | " + " | ".join(f"{t:.3g}" for t in tot) + " |")
        w("")
    ir = read_csv(os.path.join(R, "instr_ratio.csv"))
    eq = [r for r in ir if r and r[0] == "equal_error"]
    if len(eq) > 1:
        w("**The same ratio in instructions** (`bench/tools/instr_ratio.py`: callgrind, warm-up "
          "and three runs, the interpolation above on instructions instead of CPU time; the "
          "load of the machine does not change it). Target: at most 2.\n")
        w("| state error | auto | hand-written loop | auto / loop |")
        w("|---|---|---|---|")
        for _, e, ia, il, ratio in eq[1:]:
            m = [f"{float(x) / 1e6:.2f} M" if float(x) > 0 else "—" for x in (ia, il)]
            w(f"| {e} | {m[0]} | {m[1]} | {'**' + ratio + '**' if ratio else '—'} |")
        w("")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", default="bench/results")
    ap.add_argument("--quick", type=int, default=0)
    ap.add_argument("--command", default="bench/run")
    ap.add_argument("--seconds", type=int, default=0)
    a = ap.parse_args()
    R = a.results
    rows = load(R)
    refs = []
    if os.path.exists(os.path.join(R, "references.csv")):
        with open(os.path.join(R, "references.csv")) as f:
            refs = list(csv.DictReader(f))
    cases = []
    for r in rows:
        if r["case"] not in cases:
            cases.append(r["case"])
    order = ["qc-pwl", "qc-pwc", "fc-pwl-heave", "fc-pwl-roll", "fc-smooth"]
    cases.sort(key=lambda c: (order.index(c) if c in order else 99,
                              c.split("-")[1] if c.startswith("chain") else "",
                              int(c.split("-")[-1]) if c.startswith("chain") else 0))
    out = []
    w = out.append
    now = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    try:
        sundials = subprocess.run(["sh", "-c", "grep -h 'SUNDIALS_VERSION ' "
                                   "/usr/include/sundials/sundials_config.h"],
                                  capture_output=True, text=True).stdout.split('"')[1]
    except (IndexError, OSError):
        sundials = "?"
    w(f"# jounce benchmark — `{a.command}`, {now}\n")
    w(f"Machine: {machine()}. SUNDIALS {sundials} (Debian). Release build. "
      f"Wall times are medians of at least {5} timed repeats after a warm-up (short runs are "
      f"repeated until they add up to a minimum). The ratios, the figures and the growth "
      f"exponents use the median CPU time of each run's thread, which other processes on a "
      f"shared machine do not inflate (on an idle machine it is the wall time); the tables give "
      f"both. The benchmark took {a.seconds} s of wall time.\n")
    w("Error: max-norm relative state error against the reference on a 1000-interval grid "
      "(positions and velocities each relative to their largest reference value; chains with "
      "more than 64 masses on 64 evenly spaced masses). Events are matched one to one per "
      "guard and direction; *missed* are reference events with no match, *spurious* are "
      "events with none. Event error: the largest |t - t_ref| of the matched events.\n")

    # ---------------- headline -----------------
    w("## Headline\n")
    head_case = "fc-pwl-heave"
    scipy = sorted({r["integrator"] for r in rows if r["integrator"].startswith("scipy-")})
    if any(r["case"] == head_case for r in rows):
        jd = curve(rows, head_case, DEFAULT)
        levels = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11]
        w(f"**SciPy at equal achieved error** ({head_case}, 5 s): time of the fastest SciPy "
          f"method that reaches the error, over jounce's default `{DEFAULT}` and over the "
          "fastest jounce integrator with root-finding (log-log interpolation on each "
          "method's Pareto front).\n")
        w("| state error | fastest SciPy | SciPy time | jounce default | ratio | fastest jounce | "
          "its time | ratio |")
        w("|---|---|---|---|---|---|---|---|")
        for e in levels:
            sp = [(time_at(curve(rows, head_case, m), e), m) for m in scipy]
            sp = [x for x in sp if x[0] is not None]
            jt = time_at(jd, e)
            jb = [(time_at(curve(rows, head_case, m), e), m) for m in ROOTFINDING]
            jb = [x for x in jb if x[0] is not None]
            if not sp or jt is None:
                continue
            st, sm = min(sp)
            bt, bm = min(jb) if jb else (None, "—")
            w(f"| {e:.0e} | {sm} | {ms(st)} ms | {ms(jt)} ms | **{st / jt:.0f}x** | {bm} | "
              f"{ms(bt)} ms | **{st / bt:.0f}x** |")
        w("")
        w(f"**SciPy at equal tolerance** ({head_case}): the same rtol (atol = 1e-3 rtol) for "
          "both.\n")
        w("| rtol | fastest SciPy | time | its error | jounce default time | its error | ratio |")
        w("|---|---|---|---|---|---|---|")
        for tol in sorted({r["rtol"] for r in rows if r["case"] == head_case and
                           r["integrator"] in scipy and ok(r)}, reverse=True):
            sp = [r for r in rows if r["case"] == head_case and r["integrator"] in scipy and
                  r["rtol"] == tol and ok(r)]
            jr = [r for r in rows if r["case"] == head_case and r["integrator"] == DEFAULT and
                  main_row(r) and r["rtol"] == tol and ok(r)]
            if not sp or not jr:
                continue
            s = min(sp, key=tm)
            j = jr[0]
            w(f"| {tol:.0e} | {s['integrator']} | {ms(tm(s))} ms | {fmt(s['state_err'])} | "
              f"{ms(tm(j))} ms | {fmt(j['state_err'])} | **{tm(s) / tm(j):.0f}x** |")
        w("")

        # overhead against the plain CVODE loop
        pairs = [("plain-cvode-bdf-klu", "cvode-bdf-klu"), ("plain-cvode-bdf-dense", "cvode-bdf-dense"),
                 ("plain-cvode-adams", "cvode-adams")]
        w("**Overhead against the hand-written CVODE loop** (full-car-pwl from z = 100 mm, 5 s, "
          "same method, tolerances and restarts). `[stock]` is jounce run on SUNDIALS' own "
          "vector and matrix kernels (jn_sim_opts.stock_kernels), the ones the plain loop uses: "
          "that ratio is the cost of jounce's layers; the shipped build replaces Debian's "
          "unoptimised serial vector and sparse-matrix kernels and is faster than the plain "
          "loop.\n")
        w("| method | rtol | plain steps | plain time | jounce[stock] steps | time | ratio | "
          "jounce steps | time | ratio |")
        w("|---|---|---|---|---|---|---|---|---|---|")
        for plain, jn in pairs:
            for tol in (1e-4, 1e-6, 1e-8, 1e-10):
                pr = [r for r in rows if r["case"] == head_case and r["integrator"] == plain and
                      r["rtol"] == tol and r["status"] == "ok"]
                sr = [r for r in rows if r["case"] == head_case and r["integrator"] == jn + "[stock]"
                      and r["rtol"] == tol and r["status"] == "ok"]
                jr = [r for r in rows if r["case"] == head_case and r["integrator"] == jn and
                      main_row(r) and r["rtol"] == tol and r["status"] == "ok"]
                if not pr:
                    continue
                p = pr[0]
                s = sr[0] if sr else None
                j = jr[0] if jr else None

                def part(x):
                    if not x:
                        return "— | — | —"
                    return (f"{x['steps']} | {ms(tm(x))} ms | "
                            f"**{tm(x) / tm(p):.2f}**")
                w(f"| {jn} | {tol:.0e} | {p['steps']} | {ms(tm(p))} ms | {part(s)} | "
                  f"{part(j)} |")
        w("")

    explicit_section(w, rows, R, head_case)

    ins = os.path.join(R, "instructions.csv")
    if os.path.exists(ins):
        with open(ins) as f:
            ir = list(csv.DictReader(f))
        if ir:
            w("**The same in instructions** (callgrind, warm-up and three runs of each; "
              "independent of what else the machine runs):\n")
            w("| method | rtol | plain instructions | steps | jounce[stock] | steps | ratio | jounce | "
              "steps | ratio |")
            w("|---|---|---|---|---|---|---|---|---|---|")
            for r in ir:
                p, st, j = num(r["plain_instructions"]), num(r["stock_instructions"]), \
                    num(r["jounce_instructions"])
                if not (fin(p) and p > 0):
                    continue
                w(f"| {r['method']} | {r['rtol']} | {p:.4g} | {r['plain_steps']} | {st:.4g} | "
                  f"{r['stock_steps']} | **{st / p:.3f}** | {j:.4g} | {r['jounce_steps']} | "
                  f"**{j / p:.3f}** |")
            w("")

    # event-time error at rtol 1e-10
    w("**Event times at rtol 1e-10** (largest |t - t_ref| over the matched events; missed / "
      "spurious):\n")
    w("| case | " + " | ".join(ROOTFINDING) + " |")
    w("|---|" + "---|" * len(ROOTFINDING))
    for c in cases:
        cells = []
        for m in ROOTFINDING:
            rr = [r for r in rows if r["case"] == c and r["integrator"] == m and
                  main_row(r) and r["rtol"] == 1e-10 and r["status"] == "ok"]
            if not rr:
                cells.append("—")
                continue
            r = rr[0]
            cells.append(f"{fmt(r['event_err'], 2)} s ({r['missed']}/{r['spurious']})")
        if any(x != "—" for x in cells):
            w(f"| {c} | " + " | ".join(cells) + " |")
    w("")

    # chain growth
    def chain_rows(fam, integ, tol):
        got = {}
        for r in rows:
            c = r["case"]
            if c.startswith(f"chain-{fam}-") and r["integrator"] == integ and \
               main_row(r) and r["rtol"] == tol and r["status"] == "ok":
                got[int(c.split("-")[-1])] = r
        return [got[k] for k in sorted(got)]

    w("**How the cost grows** (time per simulated second at rtol 1e-4, median CPU time; the exponent p of "
      "time ~ N^p by least squares over the N measured, and between consecutive N):\n")
    w("| family | integrator | N | time per simulated s | steps | events | peak RSS | p (fit) | "
      "p (local) |")
    w("|---|---|---|---|---|---|---|---|---|")
    scaling = []
    for fam, integ in (("a", "cvode-bdf-klu"), ("a", "cvode-bdf-dense"), ("a", "cvode-bdf-noroot"),
                       ("b", "cvode-bdf-klu"), ("b", "cvode-bdf-noroot"), ("b", "rk4-fixed"),
                       ("b", "arkode-erk")):
        cr = chain_rows(fam, integ, 1e-4)
        if not cr:
            continue
        Ns = [int(r["case"].split("-")[-1]) for r in cr]
        ts = [tm(r) / r["t_end"] for r in cr]
        p = slope(Ns, ts) if len(Ns) > 1 else float("nan")
        local = ["—"] + [f"{math.log(ts[i] / ts[i - 1]) / math.log(Ns[i] / Ns[i - 1]):.2f}"
                         for i in range(1, len(Ns))]
        scaling.append((f"({fam}) {integ}", list(zip(Ns, ts))))
        for i, r in enumerate(cr):
            w(f"| ({fam}) | {integ} | {Ns[i]} | {ms(ts[i])} ms | {r['steps']} | {r['events']} | "
              f"{r['peak_rss_kb'] / 1024:.1f} MB | {fmt(p, 3) if i == 0 else ''} | {local[i]} |")
    w("")
    big = [r for r in rows if r["case"] == "chain-a-10000" and r["peak_rss_kb"]]
    if big:
        w(f"**Memory**: the chain of N = 10000 (20000 states) peaks at "
          f"{max(r['peak_rss_kb'] for r in big) / 1024:.1f} MB resident (target: under 200 MB).\n")

    # ---------------- references -----------------
    w("## References\n")
    w("Each case's reference is computed at the stated rtol (atol = 1e-3 rtol) with every switch "
      "located, and checked by a second method; *difference* is the same error measure "
      "between the two, *event diff* the largest event-time difference.\n")
    w("| case | states | guards | reference | check | rtol | check rtol | difference | event diff | "
      "events | missed/spurious | time (s) | start |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for f in sorted(refs, key=lambda r: cases.index(r["case"]) if r["case"] in cases else 99):
        w(f"| {f['case']} | {f['n_states']} | {f['n_guards']} | {f['ref']} | {f['check']} | "
          f"{f['rtol']} | {f['check_rtol']} | {fmt(num(f['state_diff']))} | "
          f"{fmt(num(f['event_diff']))} | {f['events']} | {f['missed']}/{f['spurious']} | "
          f"{fmt(num(f['ref_wall_s']))} + {fmt(num(f['check_wall_s']))} ({f['check_status']}) | "
          f"{f['start']} |")
    w("")

    # ---------------- restart policies -----------------
    pol = [r for r in rows if r["restart"] in ("keep-step", "continue")]
    # the policies against reinit, and reinit's own rows
    if pol:
        w("## Restart policy\n")
        w("What the simulator does at a switch: `reinit` (CVodeReInit / ARKStepReInit: order 1 and "
          "a fresh first step), `keep-step` (re-initialise, starting with the last step size), "
          "`continue` (no re-initialisation; the step that crossed the guard keeps the old "
          "branch's flow). Ratios against `reinit` at the same rtol, geometric mean over the "
          "tolerances measured. The default, `auto`, is `reinit` for CVODE and `keep-step` for "
          "ARKODE, chosen from these numbers.\n")
        w("| case | integrator | policy | time ratio | steps ratio | RHS ratio | error ratio | "
          "event-error ratio |")
        w("|---|---|---|---|---|---|---|---|")
        combos = []
        for r in pol:
            k = (r["case"], r["integrator"], r["restart"])
            if k not in combos:
                combos.append(k)
        for c, m, p in combos:
            rat = {"t": [], "s": [], "f": [], "e": [], "v": []}
            for r in rows:
                if r["case"] != c or r["integrator"] != m or r["restart"] != p or not ok(r):
                    continue
                base = [b for b in rows if b["case"] == c and b["integrator"] == m and
                        b["restart"] == "reinit" and b["rtol"] == r["rtol"] and ok(b)]
                if not base:
                    continue
                b = base[0]
                rat["t"].append(tm(r) / tm(b))
                rat["s"].append(r["steps"] / b["steps"] if b["steps"] else float("nan"))
                rat["f"].append(r["rhs_evals"] / b["rhs_evals"] if b["rhs_evals"] else float("nan"))
                if b["state_err"] > 0 and r["state_err"] > 0:
                    rat["e"].append(r["state_err"] / b["state_err"])
                if fin(b["event_err"]) and fin(r["event_err"]) and b["event_err"] > 0 and \
                   r["event_err"] > 0:
                    rat["v"].append(r["event_err"] / b["event_err"])

            def gm(v):
                v = [x for x in v if fin(x) and x > 0]
                return math.exp(sum(map(math.log, v)) / len(v)) if v else float("nan")
            w(f"| {c} | {m} | {p} | {gm(rat['t']):.2f} | {gm(rat['s']):.2f} | {gm(rat['f']):.2f} | "
              f"{gm(rat['e']):.2f} | {gm(rat['v']):.2f} |")
        w("")

    # ---------------- per case -----------------
    w("## Cases\n")
    w("Per case: every integrator (and peer) at every tolerance (rk4-fixed: the step h of its "
      "ladder), with the default restart policy (`auto`; the peers restart at every event). Wall and CPU time in ms (medians); RSS is the peak resident memory of the process "
      "that ran the row (one process per case and integrator). `budget`: the run was stopped "
      "after its time budget (the time shown is a lower bound), and tighter tolerances were "
      "skipped.\n")
    figs = []
    for c in cases:
        cr = [r for r in rows if r["case"] == c and main_row(r)]
        if not cr:
            continue
        ref = [f for f in refs if f["case"] == c]
        w(f"### {c}\n")
        if ref:
            w(f"{ref[0]['what']}; {ref[0]['start']}; {ref[0]['n_states']} states, "
              f"{ref[0]['n_guards']} guards, {ref[0]['events']} reference events.\n")
        w("| integrator | rtol | h | status | wall | CPU | steps | RHS | Jac | events | missed | "
          "spurious | state err | event err | RSS MB |")
        w("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in cr:
            def cell(v):
                return "—" if v in (None, -1) else str(v)
            rss = f"{r['peak_rss_kb'] / 1024:.1f}" if r["peak_rss_kb"] else "—"
            w(f"| {r['integrator']} | {r['rtol']:.0e} | {fmt(r['h']) if r['h'] else ''} | "
              f"{r['status']} | {ms(r['wall_s'])} | {ms(r.get('cpu_s'))} | {cell(r['steps'])} | "
              f"{cell(r['rhs_evals'])} | "
              f"{cell(r['jac_evals'])} | {cell(r['events'])} | {cell(r['missed'])} | "
              f"{cell(r['spurious'])} | {fmt(r['state_err'], 2)} | {fmt(r['event_err'], 2)} | "
              f"{rss} |")
        w("")
        integs = []
        for r in cr:
            if r["integrator"] not in integs:
                integs.append(r["integrator"])
        series = [(m, curve(rows, c, m)) for m in integs]
        fig = gp_curves(R, c, series, f"{c}: work-precision")
        if fig:
            figs.append(fig)
            w(f"![{c}]({fig})\n")

    if scaling:
        fig = os.path.join(R, "fig")
        with open(os.path.join(fig, "chains.dat"), "w") as f:
            for name, pts in scaling:
                f.write(f"\"{name}\"\n")
                for N, t in pts:
                    f.write(f"{N} {t:.6g}\n")
                f.write("\n\n")
        with open(os.path.join(fig, "chains.gp"), "w") as f:
            f.write(f"""# chain scaling: written by bench/summary.py, run by bench/run
set terminal pngcairo size 900,620 font ",10"
set output "chains.png"
set title "chains: time per simulated second at rtol 1e-4"
set logscale xy
set xlabel "N (masses)"
set ylabel "time per simulated second (s), median CPU time"
set key left top
set grid
nlogn(x) = 2e-5 * x * log(x)
plot for [i=0:{len(scaling) - 1}] "chains.dat" index i using 1:2 with linespoints pt (i + 4) title columnheader(1), \\
     nlogn(x) with lines dt 2 lc rgb "gray" title "N log N (slope guide)"
""")
        w("![chains](fig/chains.png)\n")
    with open(os.path.join(R, "summary.md"), "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
