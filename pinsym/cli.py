"""Command line: ``pinsym analyze`` (one network; ``--suggest-pins M``: which nodes to pin), ``pinsym chart`` (its exact stability chart in a
parameter plane) and ``pinsym reproduce`` (the paper's figures).

Bad arguments give a one-line error on stderr and exit code 2, never a traceback.

Examples
--------
>>> main(["analyze", "--graph", "ring:10", "--pinned", "0", "--c", "1", "--tau-p", "0.2", "--k", "2"])  # doctest: +ELLIPSIS
network: ring:10 (n = 10, undirected), pinned [0], c = 1, tau_r = 0, tau_p = 0.2
...
verdict: stable (certified: no root with Re >= 0)
0
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from .errors import PinsymError

__all__ = ["main"]


class _ArgumentError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit code 2
        raise _ArgumentError(message)


def _build_parser():
    from . import __version__

    p = _Parser(prog="pinsym", description="Stability of pinned networks with transmission and pinning delays.")
    p.add_argument("--version", action="version", version=f"pinsym {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    a = sub.add_parser("analyze", help="rightmost roots, stability verdict and hypothesis (H) of one network")
    _network_arguments(a, c_required=True)
    a.add_argument("--k", type=int, default=6, help="number of rightmost roots to print (default 6)")
    a.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    a.add_argument("--max-seconds", type=float, default=None,
                   help="budget of each computation; when it runs out the verdict says it is not certified")
    a.add_argument("--certify", action="store_true",
                   help="certify the verdict whatever it costs (by default a count predicted to take more "
                        "than pinsym.spectrum.CERTIFY_MAX_SECONDS = 30 s is not run, and the verdict says so)")
    a.add_argument("--suggest-pins", type=int, default=None, metavar="M",
                   help="instead of the roots: choose M pinned nodes (greedy on the exact objective; the nodes of "
                        "--pinned, if given, are kept and count in M), with the objective after each step and "
                        "the M nodes of largest degree and random sets beside it")
    a.add_argument("--objective", choices=("delay_margin", "decay_rate"), default="delay_margin",
                   help="with --suggest-pins: the exact delay margin in tau_p at the given c, tau_r (default) or "
                        "the decay rate -Re lambda_1 at the given c, tau_r, tau_p")
    a.add_argument("--method", choices=("greedy", "exhaustive"), default="greedy",
                   help="with --suggest-pins: greedy (default) or every set (small graphs)")
    a.add_argument("--random", type=int, default=None, metavar="N",
                   help="with --suggest-pins: random sets of M nodes to compare with (default 200 for the delay "
                        "margin, 50 for the decay rate: one dominant root each); 0 for none")
    a.add_argument("--seed", type=int, default=0, help="with --suggest-pins: seed of the random sets (default 0)")
    ch = sub.add_parser("chart", help="exact stability chart of one network: crossing curves and regions "
                                      "with their unstable-root counts in a parameter plane")
    _network_arguments(ch, c_required=False)
    ch.add_argument("--x", required=True, metavar="NAME:LO:HI",
                    help="abscissa: c, tau_r or tau_p and its range, e.g. c:0.1:10")
    ch.add_argument("--y", required=True, metavar="NAME:LO:HI", help="ordinate, e.g. tau_p:0:5 (one axis a delay)")
    ch.add_argument("--resolution", default="160x120", metavar="NXxNY", help="grid of the regions (default 160x120)")
    ch.add_argument("--lines", type=int, default=9, help="seed lines across the window (default 9)")
    ch.add_argument("--out", default=None, help="write the chart's figure here (.png or .pdf)")
    ch.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    ch.add_argument("--max-seconds", type=float, default=None, help="time budget of the chart")
    r = sub.add_parser("reproduce", help="execute the notebooks, regenerate figures/ and print the table "
                                         "quantity | paper | this run")
    r.add_argument("--only", action="append", default=None, metavar="STEM",
                   help="run only this notebook, a stem of pinsym.reproduce.CANONICAL (e.g. 02-single-node-pinning)")
    r.add_argument("--jobs", type=int, default=1, help="notebooks run in parallel (default 1)")
    return p


def _network_arguments(a, c_required):
    """The arguments that describe one network (``analyze`` and ``chart``)."""
    a.add_argument("--graph", required=True,
                   help="edge-list or GraphML file, or a built-in: ring:N, path:N, star:N, complete:N, "
                        "grid:RxC, karate, er:N:p:seed")
    a.add_argument("--directed", action="store_true",
                   help="read an edge-list file as directed (u v: v receives from u); default undirected")
    a.add_argument("--delimiter", default=None,
                   help="field separator of an edge-list file (default: whitespace; e.g. ',' or '\\t' for "
                        "labels with spaces)")
    a.add_argument("--duplicates", choices=("sum", "error"), default="sum",
                   help="an edge listed twice in an edge-list file (undirected: u v and v u too): add the weights "
                        "(default, as for multigraphs; a note says which) or refuse")
    a.add_argument("--weight", default="weight", help="edge attribute holding weights (default: weight)")
    a.add_argument("--pinned", required=c_required is not True, default=None,
                   help="comma-separated pinned node labels, e.g. 0,5, or @FILE: the labels in a file "
                        "(commas or whitespace)" + (" (with --suggest-pins: optional, "
                                                                       "nodes to keep)" if c_required else ""))
    if c_required:
        a.add_argument("--c", type=float, required=True, help="pinning strength c >= 0")
    else:
        a.add_argument("--c", type=float, default=1.0, help="pinning strength c > 0 when it is not an axis (default 1)")
    a.add_argument("--tau-r", type=float, default=0.0, help="transmission delay (default 0)")
    a.add_argument("--tau-p", type=float, default=0.0, help="pinning delay (default 0)")


def main(argv=None):
    """Entry point of the ``pinsym`` console script; returns the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = _build_parser().parse_args(argv)
        if args.command == "analyze":
            return _analyze(args)
        if args.command == "chart":
            return _chart(args)
        return _reproduce(args)
    except _ArgumentError as exc:
        print(f"pinsym: error: {exc}", file=sys.stderr)
        return 2
    except (PinsymError, OSError) as exc:
        print(f"pinsym: error: {exc}", file=sys.stderr)
        return 2


# ------------------------------------------------------------------------------ analyze
def _load_graph(spec, directed, weight, delimiter=None, duplicates="sum"):
    """The graph of ``--graph`` and the notes to print about how it was read."""
    import networkx as nx

    from .graphs import builtin_graph, read_edgelist

    path = Path(spec)
    if not path.exists():
        if ":" in spec or spec.lower() == "karate":
            return builtin_graph(spec), []
        raise PinsymError(f"graph: no such file or built-in graph: {spec!r}")
    if path.is_dir():
        raise PinsymError(f"graph: {spec!r} is a directory, not a graph file")
    notes = []
    if path.suffix.lower() in (".graphml", ".xml"):
        try:
            G = nx.read_graphml(path)
        except Exception as exc:  # networkx and the XML parser raise a variety of errors
            raise PinsymError(f"graph: cannot read {spec!r} as GraphML: {exc}") from None
        if G.number_of_nodes() == 0:
            raise PinsymError(f"graph: {spec!r} has no nodes")
        return _integer_labels(G), notes
    if delimiter is not None:
        delimiter = delimiter.encode().decode("unicode_escape")  # '\t' typed on a shell
    G = read_edgelist(path, directed=directed, delimiter=delimiter, weight=weight or None, duplicates=duplicates)
    dups = G.graph.get("duplicate_edges", [])
    if dups:
        u, v, lines = dups[0]
        flipped = G.graph.get("reversed_duplicates", 0)
        notes.append(f"{len(dups)} edge(s) listed more than once, their weights added (first: {u} - {v}, "
                     f"lines {', '.join(map(str, lines))})"
                     + (f"; {flipped} listed both as 'u v' and 'v u', one edge in an undirected list: "
                        "--directed reads the file as links u -> v" if flipped else "")
                     + "; --duplicates error refuses them")
    return G, notes


def _integer_labels(G):
    import networkx as nx

    try:
        mapping = {u: int(u) for u in G}
    except (TypeError, ValueError):
        return G
    if len(set(mapping.values())) != len(mapping):
        return G
    return nx.relabel_nodes(G, mapping)


def _parse_pinned(text, G):
    if text.startswith("@"):
        # a file of labels (commas or whitespace): a list of thousands of nodes exceeds the
        # length the shell allows one argument (128 KiB on Linux)
        try:
            with open(text[1:], encoding="utf-8") as fh:
                text = ",".join(fh.read().split())
        except OSError as exc:
            raise PinsymError(f"pinned: cannot read the file {text[1:]!r} ({exc.strerror})") from None
    labels = [t.strip() for t in text.split(",") if t.strip()]
    if not labels:
        raise PinsymError(f"pinned: expected comma-separated node labels, got {text!r}")
    out = []
    for t in labels:
        for cand in (t, _maybe_int(t)):
            if cand in G:
                out.append(cand)
                break
        else:
            raise PinsymError(f"pinned: node {t!r} is not in the graph")
    return out


def _maybe_int(t):
    try:
        return int(t)
    except ValueError:
        return t


def _analyze(args):
    import warnings

    from ._delta import CharacteristicMatrix
    from ._run import BudgetExceeded
    from .model import PinnedNetwork
    from . import spectrum
    from .spectrum import CertificateTooCostly, CertificateWarning, count_roots_right_of, rightmost_roots

    G, notes = _load_graph(args.graph, args.directed, args.weight, args.delimiter, args.duplicates)
    for note in notes:
        print(f"pinsym: note: {note}", file=sys.stderr)
    if args.suggest_pins is not None:
        return _suggest(args, G, notes)
    if args.pinned is None:
        raise PinsymError("--pinned: required (unless --suggest-pins M chooses the pinned nodes)")
    pinned = _parse_pinned(args.pinned, G)
    net = PinnedNetwork.from_graph(G, pinned=pinned, c=args.c, tau_r=args.tau_r, tau_p=args.tau_p,
                                   weight=args.weight or None)
    progress = sys.stderr.isatty()
    budget = {"max_seconds": args.max_seconds, "progress": progress}
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CertificateWarning)  # each root says whether it is certified
        roots = rightmost_roots(net, args.k, **budget)
    budget["certify_seconds"] = None if args.certify else spectrum.CERTIFY_MAX_SECONDS
    dom = max(roots[:2], key=lambda r: (r.value.real, r.value.imag))
    zero = CharacteristicMatrix.from_network(net).zero_root_multiplicity()
    tol = 1e-9 * max(1.0, abs(dom.value))
    why_not = None
    try:
        if zero:  # lam = 0 is a root for every delay; count the ones right of the axis around it
            n_rhp = zero + count_roots_right_of(net, 0.0, **budget)
        elif dom.value.real >= -tol:
            n_rhp = count_roots_right_of(net, -tol, **budget)
        else:
            n_rhp = count_roots_right_of(net, 0.0, **budget)
        certified = True
    except (CertificateTooCostly, BudgetExceeded) as exc:
        n_rhp = sum(r.multiplicity for r in roots if r.value.real >= -tol)
        certified = n_rhp > 0  # a root found right of the axis is itself the evidence
        count_certified = False  # ... of instability, but the count is only the roots found
        why_not = str(exc) + ("; --certify runs it anyway" if "CERTIFY_MAX_SECONDS" in str(exc) else "")
    else:
        count_certified = True
    elapsed = time.perf_counter() - t0
    bad = net.unpinned_source_components(labels=True)
    stable = n_rhp == 0
    from . import __version__

    def jlabel(u):
        return u if isinstance(u, (int, str)) and not isinstance(u, bool) else str(u)

    def jroot(r):
        return {"re": r.value.real, "im": r.value.imag, "multiplicity": r.multiplicity,
                "residual": r.residual, "certified": r.certified}

    result = {
        "pinsym_version": __version__,
        "graph": args.graph, "n": net.n, "directed": G.is_directed(), "pinned": [jlabel(p) for p in pinned],
        "pinned_index": list(net.pinned),
        "c": net.c, "tau_r": net.tau_r, "tau_p": net.tau_p,
        "dominant_root": jroot(dom), "decay_rate": -dom.value.real,
        "roots": [jroot(r) for r in roots],
        "stable": stable, "certified": certified, "roots_in_closed_rhp": n_rhp,
        "roots_in_closed_rhp_certified": count_certified, "zero_root_multiplicity": zero,
        "hypothesis_H": not bad, "unpinned_source_components": [[jlabel(u) for u in comp] for comp in bad],
        "notes": notes, "seconds": round(elapsed, 3),
    }
    if why_not:
        result["not_certified_because"] = why_not
    if args.json:
        print(json.dumps(result))
        return 0
    kind = "directed" if G.is_directed() else "undirected"
    shown_pins = f"{[p for p in pinned]}" if len(pinned) <= 20 else \
        f"{len(pinned)} nodes [{', '.join(map(str, pinned[:10]))}, ...]"
    print(f"network: {args.graph} (n = {net.n}, {kind}), pinned {shown_pins}, c = {net.c:g}, "
          f"tau_r = {net.tau_r:g}, tau_p = {net.tau_p:g}")
    print(f"{'#':>3}  {'Re lambda':>22}  {'Im lambda':>22}  {'mult':>4}  {'residual':>9}  certified")
    for i, r in enumerate(roots, 1):
        print(f"{i:>3}  {r.value.real:>22.15g}  {r.value.imag:>22.15g}  {r.multiplicity:>4}  "
              f"{r.residual:>9.1e}  {'yes' if r.certified else 'no'}")
    print(f"decay rate -Re lambda_1: {-dom.value.real:.12g}" + (" (negative: solutions grow)" if dom.value.real > 0
                                                                  else "") + ("" if dom.certified else " (not certified)"))
    if count_certified:
        print(f"roots in the closed right half-plane: {n_rhp}")
    else:
        print("roots in the closed right half-plane: " + (f"at least {n_rhp} (those found; not counted)" if n_rhp
                                                          else "none found (not counted)"))
    shown = bad if len(bad) <= 10 else f"{bad[:10]} and {len(bad) - 10} more (--json lists all)"
    print("hypothesis (H): " + ("holds" if not bad else f"fails, {len(bad)} unpinned source components {shown}"))
    if zero:
        verdict = (f"not stable: lam = 0 is an exact root of multiplicity {zero} "
                   f"({'c = 0' if net.c == 0 else 'hypothesis (H) fails'}), {n_rhp - zero} root(s) with Re > 0")
    elif stable and certified:
        verdict = "stable (certified: no root with Re >= 0)"
    elif stable:
        verdict = f"stable as far as the search sees (not certified: {why_not})"
    elif count_certified:
        verdict = f"unstable ({n_rhp} root(s) with Re >= 0)"
    elif certified:
        verdict = (f"unstable (certified by the root found with Re >= 0; at least {n_rhp} such root(s), "
                   f"not counted: {why_not})")
    else:
        verdict = f"unstable ({n_rhp} root(s) with Re >= 0, not certified)"
    print("verdict: " + verdict)
    return 0


def _jlabel(u):
    return u if isinstance(u, (int, str)) and not isinstance(u, bool) else str(u)


def _suggest(args, G, notes):
    """``analyze --suggest-pins M``: the selection, step by step, against degree and random sets."""
    import numpy as np

    from .design import evaluate_pin_sets, evaluate_pins, select_pins
    from .model import PinnedNetwork

    m = args.suggest_pins
    start = _parse_pinned(args.pinned, G) if args.pinned else []
    net = PinnedNetwork.from_graph(G, pinned=(), c=args.c, tau_r=args.tau_r, tau_p=args.tau_p,
                                   weight=args.weight or None)
    n_random = args.random if args.random is not None else (200 if args.objective == "delay_margin" else 50)
    if n_random < 0:
        raise PinsymError(f"--random: expected a number of sets >= 0, got {n_random}")
    progress = sys.stderr.isatty()
    t0 = time.perf_counter()
    sel = select_pins(net, m, objective=args.objective, method=args.method, start=start,
                      max_seconds=args.max_seconds, progress=progress)
    nodes = list(net.nodes)
    outdeg = np.asarray(net.A.sum(axis=0)).ravel()
    top = sorted(range(net.n), key=lambda i: (-outdeg[i], i))[:m]
    deg_set = [nodes[i] for i in top]
    deg_value, deg_cert = evaluate_pins(net, deg_set, objective=args.objective)
    rnd = None
    if n_random:
        rng = np.random.default_rng(args.seed)
        sets = [[nodes[i] for i in sorted(rng.choice(net.n, size=m, replace=False))] for _ in range(n_random)]
        vals, _ = evaluate_pin_sets(net, sets, objective=args.objective, progress=progress,
                                    max_seconds=args.max_seconds)
        b = int(np.argmax(vals))
        best_value, best_cert = evaluate_pins(net, sets[b], objective=args.objective)
        rnd = {"sets": n_random, "seed": args.seed, "best": [_jlabel(u) for u in sets[b]], "best_value": best_value,
               "best_certified": best_cert, "median": float(np.median(vals)),
               # below beyond rounding: sets as good as the selection (ties, e.g. a star's
               # leaves) are not counted, their margins agree with it to ~1e-15
               "fraction_below_selection": float(np.mean(vals < sel.value * (1 - 1e-9)))}
    elapsed = time.perf_counter() - t0
    what = ("delay margin in tau_p (exact first crossing)" if args.objective == "delay_margin"
            else "decay rate -Re lambda_1")

    def jnum(x):
        return float(x) if np.isfinite(x) else None

    from . import __version__

    if args.json:
        out = {"pinsym_version": __version__, "graph": args.graph, "n": net.n, "directed": G.is_directed(),
               "c": net.c, "tau_r": net.tau_r, "tau_p": net.tau_p, "m": m, "objective": args.objective,
               "method": args.method, "lazy": sel.lazy, "start": [_jlabel(u) for u in start],
               "selected": [_jlabel(u) for u in sel.nodes],
               "steps": [{"set": [_jlabel(u) for u in s_], "value": jnum(v), "certified": bool(c_)}
                         for s_, v, c_ in zip(sel.sets, sel.values, sel.certified)],
               "swaps": [{"out": _jlabel(a), "in": _jlabel(b), "value": jnum(v)} for a, b, v in sel.swaps],
               "value": jnum(sel.value), "certified": bool(sel.final_certified), "forced_by_H": sel.forced,
               "degree": {"set": [_jlabel(u) for u in deg_set], "value": jnum(deg_value), "certified": deg_cert},
               "random": rnd, "evaluations": sel.evaluations, "notes": notes + list(sel.notes),
               "seconds": round(elapsed, 3)}
        if rnd is not None:
            rnd["best_value"] = jnum(rnd["best_value"])
        print(json.dumps(out))
        return 0
    kind = "directed" if G.is_directed() else "undirected"
    print(f"network: {args.graph} (n = {net.n}, {kind}), c = {net.c:g}, tau_r = {net.tau_r:g}"
          + (f", tau_p = {net.tau_p:g}" if args.objective == "decay_rate" else ""))
    print(f"objective: {what}; method {args.method}" + (" (lazy)" if sel.lazy else ""))
    print(f"{'step':>4}  {'node':>10}  {'objective':>14}  certified")
    prev = ()
    for k, (s_, v, c_) in enumerate(zip(sel.sets, sel.values, sel.certified), 1):
        added = [u for u in s_ if u not in prev] if args.method == "greedy" else list(s_)
        prev = s_
        print(f"{k:>4}  {','.join(map(str, added)):>10}  {v:>14.8g}  {'yes' if c_ else 'no'}")
    for a, b, v in sel.swaps:
        print(f"{'swap':>4}  {str(a) + '->' + str(b):>10}  {v:>14.8g}")
    for note in sel.notes:
        print(f"note: {note}")
    print(f"suggested pinned set: {','.join(map(str, sel.nodes))} ({what.split(' (')[0]} {sel.value:.8g}, "
          f"{'certified' if sel.final_certified else 'not certified'})")
    print(f"the {m} node(s) of largest degree {','.join(map(str, deg_set))}: {deg_value:.8g}"
          + ("" if deg_value > 0 else " (hypothesis (H) fails)"))
    if rnd is not None:
        print(f"best of {n_random} random sets of {m} (seed {args.seed}) {','.join(map(str, rnd['best']))}: "
              f"{rnd['best_value']:.8g}; median {rnd['median']:.8g}; "
              f"{100 * rnd['fraction_below_selection']:.1f} % below the suggested set")
    print(f"evaluations: {sel.evaluations}; time: {elapsed:.2f} s")
    return 0


# ------------------------------------------------------------------------------ reproduce
def _window(text, option):
    parts = text.split(":")
    if len(parts) != 3:
        raise PinsymError(f"{option}: expected NAME:LO:HI (e.g. c:0.1:10), got {text!r}")
    try:
        return parts[0].strip(), float(parts[1]), float(parts[2])
    except ValueError:
        raise PinsymError(f"{option}: LO and HI must be numbers, got {text!r}") from None


def _chart(args):
    from .charts import stability_chart
    from .model import PinnedNetwork

    G, notes = _load_graph(args.graph, args.directed, args.weight, args.delimiter, args.duplicates)
    for note in notes:
        print(f"pinsym: note: {note}", file=sys.stderr)
    pinned = _parse_pinned(args.pinned, G)
    x, y = _window(args.x, "--x"), _window(args.y, "--y")
    try:
        nx_, ny_ = (int(q) for q in args.resolution.lower().split("x"))
    except ValueError:
        raise PinsymError(f"--resolution: expected NXxNY (e.g. 160x120), got {args.resolution!r}") from None
    if args.out is not None and Path(args.out).suffix.lower() not in (".png", ".pdf"):
        raise PinsymError(f"--out: expected a .png or .pdf file, got {args.out!r}")
    net = PinnedNetwork.from_graph(G, pinned=pinned, c=args.c, tau_r=args.tau_r, tau_p=args.tau_p,
                                   weight=args.weight or None)
    t0 = time.perf_counter()
    chart = stability_chart(net, x=x, y=y, resolution=(nx_, ny_), lines=args.lines,
                            max_seconds=args.max_seconds, progress=sys.stderr.isatty())
    elapsed = time.perf_counter() - t0
    if args.out is not None:
        import matplotlib

        matplotlib.use("Agg")
        from . import plotting

        plotting.use_style()
        ax = plotting.stability_chart(chart)
        ax.set_title(f"{args.graph}, pinned {','.join(map(str, pinned))}", fontsize=9)
        ax.figure.savefig(args.out, metadata=plotting.PNG_METADATA if args.out.lower().endswith(".png")
                          else plotting.PDF_METADATA)
    cells = [int(q) for q in __import__("numpy").bincount(chart.region.ravel(), minlength=len(chart.counts))]
    stable_fraction = float(chart.stable.mean())
    from . import __version__

    if args.json:
        out = {"pinsym_version": __version__, "graph": args.graph, "n": net.n, "pinned": list(pinned),
               "c": net.c, "tau_r": net.tau_r, "tau_p": net.tau_p,
               "x": list(chart.x), "y": list(chart.y), "resolution": [nx_, ny_],
               "stable_fraction": stable_fraction,
               "regions": [{"count": c, "certified": bool(f), "point": list(p), "cells": k}
                           for c, f, p, k in zip(chart.counts, chart.confirmed, chart.points, cells)],
               "curves": [{"branch": b.branch, "multiplicity": b.multiplicity, "ends": list(b.ends),
                           "x": b.x.tolist(), "y": b.y.tolist(), "omega": b.omega.tolist(),
                           "residual": b.residual} for b in chart.curves],
               "figure": args.out, "seconds": round(elapsed, 3), "notes": notes}
        print(json.dumps(out))
        return 0
    print(f"network: {args.graph} (n = {net.n}), pinned {pinned}, c = {net.c:g}, tau_r = {net.tau_r:g}, "
          f"tau_p = {net.tau_p:g}")
    print(f"window: {x[0]} in [{x[1]:g}, {x[2]:g}], {y[0]} in [{y[1]:g}, {y[2]:g}], grid {nx_}x{ny_}")
    print(f"crossing curves: {len(chart.curves)} ({chart.curves.traced} traced from {chart.curves.seeds} seeds)")
    print(f"regions: {len(chart.counts)}, {sum(chart.confirmed)} certified by a root count; "
          f"stable part of the window: {100 * stable_fraction:.1f} %")
    order = sorted(range(len(chart.counts)), key=lambda r: -cells[r])
    print("  roots in Re > 0 | cells | certified | interior point")
    for r in order[:12]:
        px, py = chart.points[r]
        print(f"  {chart.counts[r]:>15} | {cells[r]:>5} | {'yes' if chart.confirmed[r] else 'no':>9} | "
              f"{x[0]} = {px:.4g}, {y[0]} = {py:.4g}")
    if len(order) > 12:
        print(f"  ... and {len(order) - 12} smaller regions")
    if args.out is not None:
        print(f"figure: {args.out}")
    print(f"time: {elapsed:.2f} s")
    return 0


def _reproduce(args):
    from .reproduce import run_notebooks

    return run_notebooks(only=args.only, jobs=args.jobs)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
