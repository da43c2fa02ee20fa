"""Re-run every SLS/MLS result of a fuzz campaign slice that the measure calls wrong, and show
whether its stage 1 is better than the best reference's (issue 14, the stage-1 ties).

    python benchmarks/fuzz_ties.py [--n 100000] [--seed 0] [--jobs 2] [--family F ...]

The problems are those of ``flightopt fuzz --n N --seed S`` (all eleven families cycled, the
same indices), restricted to ``--family`` (default near-singular and tight). For each result
reported optimal whose stage-1 or stage-2 gap (fuzz.stages) against the best reference exceeds
the wrong-threshold it prints: family, index, method, engine, entry, cond, the stage-1 gap to
the best reference (negative: ours is better), the same for the reference closest in stage 1,
the stage-2 gap, the iterations and the verdict of fuzz.gap (wrong, or stage 1 better than
every reference beyond rounding, fuzz.stage_one_tie); first the campaign's table of these
problems (SLS and MLS rows, the counts of ``flightopt fuzz``; its runtime line is not).
"""

import argparse
import json
from concurrent.futures import ProcessPoolExecutor

from flightopt.allocation import fuzz
from flightopt.allocation.result import Status


def _chunk(args):
    seed, fams, start, stop = args
    names = list(fuzz.FAMILIES)
    rows, caps, counts, cases = [], [], {}, []
    for i in range(start, stop):
        fam = names[i % len(names)]
        if fam not in fams:
            continue
        case = fuzz.make_case(fam, seed, i)
        if case.cond > 1e8:
            continue
        ms = ["sls", "mls"]
        runs = {m: [(e, x, fuzz._attempt(case, m, e, x)) for e in fuzz.ENGINES
                    for x in fuzz.ENTRIES[e]] for m in ms}
        thr = fuzz.wrong_threshold(case.cond)
        refs = fuzz.references(case, "sls", None, fuzz.CHEAP_REFERENCES["two-stage"])
        verdict = fuzz._verdict(case, "sls", None, thr, refs)
        if fuzz._needs_tiebreak(case, ms, runs, None, thr, refs, verdict):
            refs.update(fuzz.references(case, "sls", None, ("proxqp",)))
            verdict = fuzz._verdict(case, "sls", None, thr, refs)
        uref, disagree = verdict
        fuzz._judge_kind(case, ms, runs, False, counts, cases)  # the campaign's table
        for m in ms:
            for e, x, res in runs[m]:
                if isinstance(res, Exception):
                    continue
                u, status, it = res
                if status is Status.ITERATION_LIMIT:
                    caps.append((fam, i, m, e, x))
                if disagree or status is not Status.OPTIMAL:
                    continue
                s1, s2 = fuzz.stages(case, u, uref)
                if max(s1, s2) <= thr:  # neither stage off the best reference
                    continue
                d = fuzz.gap(case, m, u, uref, None)
                s1_each = {b: fuzz.stages(case, u, r)[0] for b, r in refs.items()}
                rows.append(dict(family=fam, index=i, method=m, engine=e, entry=x,
                                 cond=case.cond, thr=thr, s1=s1, s2=s2, s1_each=s1_each,
                                 iterations=it, tie=fuzz.stage_one_tie(case), wrong=bool(d > thr)))
    return rows, caps, (counts, cases)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=100000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--family", action="append")
    ap.add_argument("--json")
    a = ap.parse_args()
    fams = tuple(a.family or ("near-singular", "tight"))
    size = 1100
    tasks = [(a.seed, fams, s, min(a.n, s + size)) for s in range(0, a.n, size)]
    rows, caps = [], []
    table = fuzz.CampaignResult(a.n, a.seed, jobs=a.jobs)
    with ProcessPoolExecutor(a.jobs) as pool:
        for r, c, part in pool.map(_chunk, tasks):
            rows += r
            caps += c
            fuzz._merge(table, part, 10)
    print(table.markdown())
    rows.sort(key=lambda w: (w["family"], w["index"], w["method"], w["engine"], w["entry"]))
    print("family index method engine entry cond s1(best ref) s1(closest ref) s2 its verdict")
    for w in rows:
        closest = max(w["s1_each"].values())
        w["better"] = bool(closest < -w["tie"])
        print(f"{w['family']} {w['index']} {w['method']} {w['engine']} {w['entry']} "
              f"{w['cond']:.2g} {w['s1']:.3g} {closest:.3g} {w['s2']:.3g} {w['iterations']} "
              f"{'WRONG' if w['wrong'] else 'stage-1 better'}")
    better = sum(w["better"] for w in rows)
    pairs = len({(w["index"], w["method"]) for w in rows})
    print(f"{len(rows)} results optimal with a stage-1 or stage-2 gap > threshold, {pairs} "
          "problem x method; "
          f"stage 1 better than every reference beyond rounding: {better}; wrong by the new "
          f"measure: {sum(w['wrong'] for w in rows)}; caps: {len(caps)}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(dict(rows=rows, caps=caps), f, indent=1)


if __name__ == "__main__":
    main()
