"""``netsim``: validate, run, step, inspect, plot, list and graph networks.

Exit codes: 0 success, 2 invalid input (config, data, arguments; one line on stderr),
1 anything else (a netsim bug keeps its traceback) and Ctrl-C (one line, no traceback;
files are written atomically, so none is left half-written).

Plugins: every command takes ``--import MODULE`` (a module name or a ``.py`` file, may be
repeated); the environment variable ``NETSIM_IMPORT`` (modules separated by ``:`` or ``,``)
and installed packages' entry points in the group ``netsim.plugins`` are imported too, so
the unit functions, link kinds and relations they register can be named in YAML.
"""

from __future__ import annotations

import argparse
import re
import signal
import sys
from pathlib import Path

from netsim import shipped
from netsim.cli import INTERRUPTED, IS_COMMAND, _interrupted_while_importing
from netsim.errors import NetsimError


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, as for every user mistake
        where = "" if self.prog == "netsim" else f"{self.prog}: "  # a subcommand names itself
        sys.stderr.write(f"netsim: error: {where}{message}\n")
        raise SystemExit(2)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="netsim", description="Feldman-Ballard connectionist network simulator.")
    p.add_argument("--version", action="version", version=_version(),
                   help="print netsim's version and exit")
    plugins = argparse.ArgumentParser(add_help=False)
    plugins.add_argument("--import", dest="imports", action="append", default=[],
                         metavar="MODULE", help="import MODULE (a name or a .py file) first, "
                         "so the unit functions, link kinds and relations it registers can "
                         "be used (also: NETSIM_IMPORT, entry points netsim.plugins)")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _add = sub.add_parser

    def add_parser(*a, **k):
        return _add(*a, parents=[plugins], **k)

    sub.add_parser = add_parser

    v = sub.add_parser("validate", help="validate network and config files")
    v.add_argument("paths", nargs="+", metavar="PATH",
                   help="network or config files, or names of shipped ones (foe, tta_plane)")
    v.add_argument("--set", dest="overrides", action="append", default=[], metavar="K=V",
                   help="override a config or network value by key path (repeatable)")
    v.add_argument("--expand", action="store_true",
                   help="print the network with foreach and extends expanded (and --set "
                        "applied) as plain YAML, instead of the summary")

    r = sub.add_parser("run", help="run a config into a run directory")
    r.add_argument("config", nargs="?", default=None,
                   help="a config file, or the name of a shipped config (experiment1, "
                   "foe_plane, hs_sinusoid1, ...); with --resume optional (the run's own "
                   "config.resolved.yaml is used; a CONFIG given must describe the same run)")
    r.add_argument("--out", default=None, help="run directory (default: runs/<config name>); "
                   "must be new or empty")
    r.add_argument("--force", action="store_true",
                   help="replace the run already in --out (its files are removed first)")
    r.add_argument("--set", dest="overrides", action="append", default=[], metavar="K=V",
                   help="override a config or network value by key path")
    r.add_argument("--steps", type=_nonneg, default=None,
                   help="steps to run now (default: the config's run.steps, less any done)")
    r.add_argument("--resume", default=None, metavar="DIR",
                   help="continue the run in DIR from its checkpoint, with its own "
                   "config.resolved.yaml; --set may change only run.steps, run.progress, "
                   "run.checkpoint_every, run.kernels")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")

    s = sub.add_parser("step", help="step a config, printing a summary of a population")
    s.add_argument("config", help="a config file, or the name of a shipped config")
    s.add_argument("--steps", type=_nonneg, default=1, help="steps to take (default: 1)")
    s.add_argument("--show", required=True, metavar="POP", action="append",
                   help="population to summarise after every step (repeatable)")
    s.add_argument("--set", dest="overrides", action="append", default=[], metavar="K=V",
                   help="override a config or network value by key path (repeatable)")

    i = sub.add_parser("inspect", help="print one unit of a run or a config at any step")
    i.add_argument("run_dir", metavar="RUN_DIR|CONFIG",
                   help="a run directory written by netsim run, or a config (stepped to --step)")
    i.add_argument("--unit", required=True, metavar="POP[i,j]",
                   help="the unit: population name and index, e.g. 'flow[50,50]', or axis "
                        "values, e.g. 'foe[foe_x=80.0, foe_y=55.0]' (nearest bin)")
    i.add_argument("--step", type=_nonneg, default=None, metavar="K",
                   help="the state after K steps (a run is replayed from its "
                        "config.resolved.yaml; default: the run's last step, a config's 0)")
    i.add_argument("--set", dest="overrides", action="append", default=[], metavar="K=V",
                   help="override a config or network value by key path (repeatable)")

    pl = sub.add_parser("plot", help="plot a population of a run or a config at any step")
    pl.add_argument("run_dir", metavar="RUN_DIR|CONFIG",
                    help="a run directory written by netsim run, or a config")
    pl.add_argument("--step", type=_nonneg, default=None, metavar="K",
                    help="the state after K steps (as for inspect)")
    pl.add_argument("--population", required=True, metavar="POP",
                    help="the population to draw")
    pl.add_argument("--field", default=None,
                    help="the field to draw (default: flow as arrows, else the output)")
    pl.add_argument("--out", required=True, metavar="PNG", help="the .png file to write")
    pl.add_argument("--mask", default=None, metavar="NAME",
                    help="draw what mask NAME cut (links over --population's image, or "
                         "the disabled sources) instead of the population alone")

    an = sub.add_parser("animate", help="animated GIF of a population's probe records")
    an.add_argument("run_dir", help="a run directory written by netsim run")
    an.add_argument("--population", required=True, metavar="POP",
                    help="a probed population")
    an.add_argument("--field", default=None,
                    help="the field to show (default: |(u, v)| when both were probed, "
                         "else the first probed field)")
    an.add_argument("--fps", type=float, default=5.0, help="frames per second (default 5)")
    an.add_argument("--out", required=True, metavar="GIF", help="the .gif file to write")

    sc = sub.add_parser("schema", help="print or write the JSON Schema of network, config or "
                        "sweep files (for editors)")
    sc.add_argument("kind", choices=("network", "config", "sweep"),
                    help="network, config or sweep files")
    sc.add_argument("--out", default=None, metavar="FILE",
                    help="write the schema to FILE atomically (default: print it)")

    n = sub.add_parser("new", help="write a commented starting network or config file")
    n.add_argument("kind", choices=("network", "config"), help="which file to start")
    n.add_argument("name", help="its name (also the file's, by default)")
    n.add_argument("--network", default=None, metavar="FILE",
                   help="the network file the new config runs (required for config)")
    n.add_argument("--out", default=None, metavar="FILE",
                   help="file to write; never overwritten ('-': print it; default: "
                        "networks/NAME.yaml or configs/NAME.yaml)")

    fg = sub.add_parser("figures", help="reproduce the paper: Figure 4 (the FOE), Experiments "
                        "1 and 2, Figures 6-12 as PNG, report.md and report.html")
    fg.add_argument("--out", default="out/paper", metavar="DIR",
                    help="output folder (default: out/paper)")
    fg.add_argument("--no-progress", action="store_true", help="no progress bars")
    fg.add_argument("--configs", default=None, metavar="DIR",
                    help="folder of experiment1.yaml and experiment2.yaml (default: ./configs, "
                         "else the shipped configs)")
    fg.add_argument("--combined", action="store_true",
                    help="also run the combined flow-and-motion network (networks/combined.yaml "
                         "on the one_body scene, with and without feedback): its Figure 5 "
                         "counterpart, segmentation overlay, convergence curves and the issue's "
                         "acceptance numbers join the report (minutes, not seconds; off by "
                         "default)")
    fg.add_argument("--combined-scene", default=None,
                    choices=("one_body", "two_bodies", "three_bodies"),
                    help="with --combined: the scene, configs/combined_<scene>.yaml (default: "
                         "one_body); the motion errors and IoU are body 1's")
    fg.add_argument("--combined-size", type=int, default=None, metavar="PX",
                    help="with --combined: the scene's image size (default: the config's 128)")
    fg.add_argument("--combined-steps", type=int, default=None, metavar="N",
                    help="with --combined: steps per run (default: the config's run.steps)")
    fg.add_argument("--combined-network", default=None, choices=shipped.COMBINED_NETWORKS,
                    help="with --combined: the network, networks/<name>.yaml (default: the "
                         "config's, combined; combined_fill: the cut's records filled in "
                         "from their own side, docs/combined.md)")
    _add_list_and_graph(sub)

    sh = sub.add_parser("show", help="an interactive stepper window: step, run/pause, reset, "
                        "pick a population and field, click a unit to inspect it")
    sh.add_argument("target", metavar="CONFIG|RUN_DIR",
                    help="a config (or shipped config name), or a run directory")
    sh.add_argument("--step", type=_nonneg, default=None, metavar="K",
                    help="start from the state after K steps (as for inspect)")
    sh.add_argument("--set", dest="overrides", action="append", default=[], metavar="K=V",
                    help="override a config or network value by key path (repeatable)")
    sh.add_argument("--population", default=None, metavar="POP",
                    help="the population shown first (default: the input population)")
    sh.add_argument("--field", default=None, help="the field shown first (default: flow as "
                    "arrows, else the output)")
    sh.add_argument("--save-frames", default=None, metavar="DIR",
                    help="no window: write what it would show after each of --steps steps "
                         "as DIR/step_KKKK.png, then exit")
    sh.add_argument("--steps", type=_nonneg, default=None, metavar="N",
                    help="steps to take with --save-frames (required with it)")
    _sweep_parser(sub)
    return p


def _sweep_parser(sub) -> None:
    sw = sub.add_parser("sweep", help="run a parameter sweep (restartable) on local cores "
                        "or a Dask cluster")
    sw.add_argument("sweep", metavar="SWEEP.yaml", help="a sweep file (docs/sweeps.md), or "
                    "the name of a shipped one (noise_ratio, foe_outliers, ...)")
    sw.add_argument("--out", default=None, metavar="DIR",
                    help="output folder (default: sweeps/<sweep name>); finished points "
                         "there are skipped")
    sw.add_argument("--workers", type=_positive, default=None, metavar="N",
                    help="worker processes (default: the usable cores; 1: in this process)")
    sw.add_argument("--scheduler", choices=("local", "dask"), default="local",
                    help="local: a process pool; dask: a distributed.LocalCluster, or the "
                         "scheduler at --address")
    sw.add_argument("--address", default=None, metavar="tcp://HOST:PORT",
                    help="a running Dask scheduler (with --scheduler dask)")
    sw.add_argument("--plot-dir", default=None, metavar="DIR",
                    help="also write the sweep's plot and summary tables into DIR (as "
                         "NAME.png and NAME.md)")
    sw.add_argument("--no-progress", action="store_true", help="no progress bar")


def _positive(text: str) -> int:
    n = _nonneg(text)
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a number >= 1, found {n}")
    return n


def _nonneg(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, found '{text}'") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, found {n}")
    return n


def main(argv: list[str] | None = None) -> int:
    if signal.getsignal(signal.SIGINT) is _interrupted_while_importing:
        signal.signal(signal.SIGINT, signal.default_int_handler)  # the imports are done
    try:
        args = _parser().parse_args(argv)
        try:
            load_plugins(args.imports)
            return {"validate": cmd_validate, "run": cmd_run, "step": cmd_step,
                    "inspect": cmd_inspect, "plot": cmd_plot, "schema": cmd_schema,
                    "new": cmd_new, "figures": cmd_figures, "list": cmd_list,
                    "graph": cmd_graph, "animate": cmd_animate,
                    "sweep": cmd_sweep, "show": cmd_show}[args.command](args) or 0
        except NetsimError as exc:
            sys.stderr.write(f"netsim: error: {exc.one_line()}\n")
            return 2
    except Exception as exc:
        # A Ctrl-C that lands while a module makes its classes (a cold import of networkx)
        # reaches here as the RuntimeError of __set_name__, caused by the KeyboardInterrupt.
        if not _caused_by_interrupt(exc):
            raise
        return _interrupted()
    except KeyboardInterrupt:
        return _interrupted()


def _caused_by_interrupt(exc: BaseException | None) -> bool:
    while exc is not None:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__cause__
    return False


def _interrupted() -> int:
    """The one line and exit code 1 of an interrupted command."""
    # Every file is written atomically: an interrupted write left its target as it was.
    sys.stderr.write(INTERRUPTED)
    # CPython quirk: a KeyboardInterrupt that lands inside a string exec (dataclasses,
    # namedtuple make classes that way) sets an "unhandled Ctrl-C" flag even though it
    # is caught here, and under ``python -m`` the process then dies of SIGINT (-2)
    # instead of exiting 1.  Every string exec clears the flag at its start.
    exec("")  # noqa: S102 - an empty string: resets the flag, runs nothing
    if IS_COMMAND:
        # An object whose constructor the Ctrl-C cut short (numba's and llvmlite's
        # compiler objects, while a kernel is loaded or compiled) can fail in its
        # __del__ when the interpreter exits, and Python would print "Exception ignored
        # in ..." with a traceback after the one line: the user interrupted, so that is
        # noise.  Only in the command's own process; a library caller keeps its hook.
        sys.unraisablehook = _ignore_unraisable
    return 1


def _ignore_unraisable(unraisable) -> None:  # pragma: no cover - runs at interpreter exit
    pass


#: Environment variable naming plugin modules to import (``:`` or ``,`` between them).
IMPORT_ENV = "NETSIM_IMPORT"
#: Entry point group of installed plugin packages.
PLUGIN_GROUP = "netsim.plugins"


def load_plugins(imports: list[str] = ()) -> list[str]:
    """Import the plugin modules: entry points of group ``netsim.plugins``, then
    ``$NETSIM_IMPORT``, then ``imports`` (``--import``); return the names imported.

    Examples
    --------
    >>> import os
    >>> os.environ.pop("NETSIM_IMPORT", None) and None
    >>> "netsim.builder.units" in load_plugins(["netsim.builder.units"])
    True
    >>> load_plugins(["no_such_plugin_xyz"])
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: --import: cannot import 'no_such_plugin_xyz': ...
    """
    import os
    from importlib.metadata import entry_points

    from netsim.spec.jsonschema import import_modules

    done = []
    for ep in entry_points(group=PLUGIN_GROUP):
        try:
            ep.load()
        except Exception as exc:  # noqa: BLE001 - a broken installed plugin is named
            raise NetsimError(f"cannot load plugin '{ep.name}' ({ep.value}) of entry point "
                              f"group {PLUGIN_GROUP}: {type(exc).__name__}: {exc}",
                              key="--import") from None
        done.append(ep.value)
    env = [m.strip() for m in re.split(r"[,:]", os.environ.get(IMPORT_ENV, "")) if m.strip()]
    try:
        import_modules(env)
    except NetsimError as exc:
        raise NetsimError(exc.message, file=exc.file, key=IMPORT_ENV) from None
    import_modules(list(imports))
    return done + env + list(imports)


# ---------------------------------------------------------------------------- commands


def _is_network(path: str) -> bool:
    """A config names its ``network``; otherwise the file's keys decide (closest names
    count, so a misspelt ``populatoins`` is still reported against the network schema)."""
    import difflib

    from netsim.spec.config import CONFIG
    from netsim.spec.network import NETWORK
    from netsim.spec.yamlio import load_yaml

    data, _ = load_yaml(path)
    if not isinstance(data, dict) or "network" in data:
        return False
    if "populations" in data:
        return True
    net_only = [k for k in NETWORK.fields if k not in CONFIG.fields]
    cfg_only = [k for k in CONFIG.fields if k not in NETWORK.fields]

    def score(names):
        return sum(bool(difflib.get_close_matches(str(k), names, n=1, cutoff=0.6))
                   for k in data)

    return score(net_only) > score(cfg_only)


def _is_sweep(path: str) -> bool:
    """A sweep file names a base ``config`` and no ``network``."""
    from netsim.spec.yamlio import load_yaml

    data, _ = load_yaml(path)
    return isinstance(data, dict) and "config" in data and "network" not in data


def _validate_sweep(path: str) -> None:
    from netsim.sweep.runner import prepare
    from netsim.sweep.spec import load_sweep

    spec = load_sweep(path)
    tasks = prepare(spec)  # every point's config and parameters
    print(f"ok {path}: sweep '{spec.name}': {len(tasks)} points of point function "
          f"'{spec.data['point']['function']}'")


def cmd_validate(args) -> int:
    from netsim.experiment import simulator_for
    from netsim.kernels.costs import describe
    from netsim.spec.config import load_config, load_network, parse_set
    from netsim.spec.network import DEFAULT_MAX_BYTES, check_size

    for path in map(str, map(shipped.resolve, args.paths)):
        if _is_sweep(path):
            _validate_sweep(path)
        elif _is_network(path):
            overrides = [(*parse_set(o), ("--set", None)) for o in args.overrides]
            spec = load_network(path, overrides)
            if args.expand:
                _print_expanded(spec, path)
                continue
            if spec.retina is not None or not any(
                    p.kind == "retinotopic" and p.shape is None
                    for p in spec.populations.values()):
                check_size(spec, spec.retina, DEFAULT_MAX_BYTES)
            print(f"ok {path}: network '{spec.name}': {len(spec.populations)} populations, "
                  f"{len(spec.links)} link families" + _size_text(spec, spec.retina)
                  + _decomposition_text(spec) + _graph_text(spec))
        else:
            exp = load_config(path, args.overrides)
            if args.expand:
                _print_expanded(exp.network, path)
                continue
            sim = simulator_for(exp)
            m = sim.model
            print(f"ok {path}: config '{exp.name}' -> network '{exp.network.name}': "
                  f"{m.n_units:,} units, {m.n_links:,} links, {m.state_bytes:,} bytes of "
                  f"state; pipeline depth {max(m.pipeline_depth().values(), default=0)}"
                  + _decomposition_text(exp.network) + _graph_text(m.spec, m) + "; "
                  + describe(m))
    return 0


def _print_expanded(spec, path: str) -> None:
    from netsim.spec.schema import thawed
    from netsim.spec.yamlio import dump_yaml

    print(f"# network '{spec.name}' from {path}, expanded: foreach and extends resolved, "
          f"overrides applied")
    print(dump_yaml(thawed(spec.declared)), end="")


def _decomposition_text(spec) -> str:
    # Section 4, "Hough Decompositions": the units of the parameter spaces as declared
    # beside one space over all their axes (the paper's 100^8 for eight parameters).
    from netsim.spec.network import parameter_unit_counts

    declared, whole = parameter_unit_counts(spec)
    if not declared:
        return ""
    return (f"; parameter units: {declared:,} as declared, {whole:,} in one undecomposed "
            f"space ({whole / declared:.3g}x)")


def _size_text(spec, retina) -> str:
    try:
        return f", {spec.unit_count(retina):,} units, {spec.state_bytes(retina):,} bytes"
    except ValueError:
        return " (retina from the input)"


def _graph_text(spec, model=None) -> str:
    # Nodes and edges as `netsim graph` writes them, cycles, what nothing feeds or reads.
    from netsim.builder.graph import graph_report, graph_text, network_graph

    return "; " + graph_text(graph_report(network_graph(spec, model=model)))


def cmd_run(args) -> int:
    from netsim.rundir import check_out, resume_config, run_experiment
    from netsim.spec.config import load_config

    if args.resume is not None:
        if args.out is not None and Path(args.out) != Path(args.resume):
            raise NetsimError("--resume writes into the directory it resumes; leave out --out",
                              key="--out")
        if args.force:
            raise NetsimError("--force replaces a run, --resume continues one; choose one",
                              key="--force")
        out = args.resume
        check_out(out, resume=True)
        config = shipped.resolve(args.config, ("configs",)) if args.config else None
        exp = resume_config(out, config, args.overrides)
    else:
        if args.config is None:
            raise NetsimError("give a CONFIG to run (or --resume RUN to continue one)",
                              key="CONFIG")
        if args.out is not None:
            check_out(args.out, force=args.force)  # before the config is even read
        config = shipped.resolve(args.config, ("configs",))
        if Path(config).is_file() and _is_network(str(config)):
            raise NetsimError("is a network file; netsim run takes a config that names it "
                              "(network: FILE); `netsim new config NAME --network FILE` "
                              "writes one", file=str(config))
        exp = load_config(config, args.overrides)
        out = args.out if args.out is not None else _default_out(exp)
    result = run_experiment(exp, out, steps=args.steps, resume=args.resume is not None,
                            progress=False if args.no_progress else None, force=args.force)
    metrics = result.get("metrics") or {}
    bits = [f"{k}={metrics[k]:.4g}" for k in ("aae_deg", "epe", "density")
            if isinstance(metrics.get(k), (int, float))]
    state = "interrupted at step " + str(result["steps"]) if result["interrupted"] else \
        f"{result['steps']} steps"
    print(f"{out}: {state} in {result['seconds']:.2f} s" + (": " + ", ".join(bits) if bits
                                                           else ""))
    _print_answer(result)
    return 1 if result["interrupted"] else 0


def _print_answer(result: dict) -> None:
    """The estimate in physical units, errors against the truth, and warnings (stderr)."""
    from netsim.analysis.answer import format_answer

    if "estimate" not in result:
        return
    for line in format_answer(result):
        stream = sys.stderr if line.startswith("warning:") else sys.stdout
        print(("netsim: " + line) if stream is sys.stderr else line, file=stream)


_RUN_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")


def _default_out(exp) -> str:
    """``runs/<name>``; a name that is not one plain folder name would escape ``runs/``."""
    if not _RUN_NAME.match(exp.name) or exp.name in (".", ".."):
        raise exp.error(("name",), f"'{exp.name}' is not a plain folder name (letters, "
                        "digits, _, - and ., not starting with .); it names the run folder "
                        "runs/<name>: rename it or give --out")
    return str(Path("runs") / exp.name)


def cmd_step(args) -> int:
    from netsim.cli.looking import winners
    from netsim.experiment import load

    sim = load(shipped.resolve(args.config, ("configs",)), args.overrides)
    for name in args.show:
        sim[name]  # unknown names fail before any step
    for _ in range(args.steps):
        sim.step()
        for name in args.show:
            for row in sim.summary(name):
                arg = ",".join(map(str, row["argmax"]))
                print(f"step {sim.n_steps:4d} {name}.{row['field']}: min={row['min']:.6g} "
                      f"max={row['max']:.6g} mean={row['mean']:.6g} argmax=[{arg}]")
            for line in winners(sim, name):  # the readouts of the population, in its units
                print(f"step {sim.n_steps:4d} {name} winner {line}")
    return 0


_UNIT = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*\[\s*(-?\d+(?:\s*,\s*-?\d+)*)\s*,?\s*\]\s*$")


def cmd_inspect(args) -> int:
    from netsim.cli.looking import open_target, parse_unit

    if not _UNIT.match(args.unit) and "=" not in args.unit:
        raise NetsimError(f"expected POP[i,j] or POP[axis=value, ...], found '{args.unit}'",
                          key="--unit")
    sim = open_target(args.run_dir, args.step, args.overrides)
    pop, index = parse_unit(args.unit, sim)
    print(sim.inspect(pop, index))
    return 0


def cmd_plot(args) -> int:
    from netsim.viz.maps import plot_population

    out = Path(args.out)
    if out.suffix.lower() != ".png":
        raise NetsimError(f"expected a .png file name, found '{out.name}'", key="--out")
    if not out.parent.is_dir():
        raise NetsimError("folder does not exist", key="--out", file=str(out.parent))
    from netsim.cli.looking import open_target

    sim = open_target(args.run_dir, args.step)
    view = sim[args.population]
    if args.field is not None:
        view.field(args.field)
    if args.mask is not None:
        from netsim.viz.masks import save_mask_figure

        save_mask_figure(sim.model, args.mask, out, field=args.field, step=sim.n_steps)
    else:
        plot_population(sim.model.populations[args.population], args.field, out,
                        step=sim.n_steps)
    print(f"wrote {out}")
    return 0


def cmd_animate(args) -> int:
    from netsim.viz.animate import animate_run

    out, n = animate_run(args.run_dir, args.population, args.out, field=args.field,
                         fps=args.fps)
    print(f"wrote {out} ({n} frames)")
    return 0


def cmd_show(args) -> int:
    from netsim.cli.looking import open_target
    from netsim.viz.stepper import Stepper, interactive_backend

    if args.save_frames is None and args.steps is not None:
        raise NetsimError("--steps goes with --save-frames DIR", key="--steps")
    if args.save_frames is not None:
        if args.steps is None:
            raise NetsimError("--save-frames needs --steps N", key="--save-frames")
        if Path(args.save_frames).exists() and not Path(args.save_frames).is_dir():
            raise NetsimError("not a folder", key="--save-frames", file=args.save_frames)
    else:
        interactive_backend()  # before building: no window, nothing to do
    sim = open_target(args.target, args.step, args.overrides)
    st = Stepper(sim, args.population, args.field)
    if args.save_frames is None:
        st.show()
        return 0
    paths = st.save_frames(args.save_frames, args.steps)
    print(f"wrote {len(paths)} frames to {args.save_frames}")
    return 0


def cmd_schema(args) -> int:
    from netsim.spec.jsonschema import schema_text, write_schema

    if args.out is None or args.out == "-":
        sys.stdout.write(schema_text(args.kind))
        return 0
    out = Path(args.out)
    if not out.parent.is_dir():
        raise NetsimError("folder does not exist", key="--out", file=str(out.parent))
    write_schema(args.kind, out)
    print(f"wrote {out}")
    return 0


_NEW_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")


def cmd_new(args) -> int:
    import os

    from netsim.spec.config import load_network
    from netsim.templates import config_template, network_template, schema_ref

    if not _NEW_NAME.match(args.name):
        raise NetsimError(f"expected a name of letters, digits, _, - and ., found "
                          f"'{args.name}'", key="NAME")
    if args.kind == "network" and args.network is not None:
        raise NetsimError("--network is for `netsim new config`", key="--network")
    if args.kind == "config" and args.network is None:
        raise NetsimError("a config needs the network it runs: add --network FILE",
                          key="--network")
    folder = "networks" if args.kind == "network" else "configs"
    out = None if args.out == "-" else Path(args.out or Path(folder) / f"{args.name}.yaml")
    if out is not None:
        if out.exists():
            raise NetsimError("file exists; netsim new never overwrites: choose another "
                              "--out or remove it", file=str(out))
        if args.out is None:
            out.parent.mkdir(parents=True, exist_ok=True)
        elif not out.parent.is_dir():
            raise NetsimError("folder does not exist", key="--out", file=str(out.parent))
    here = out.parent if out is not None else Path.cwd()
    ref, found = schema_ref(args.kind, here)
    if args.kind == "network":
        text = network_template(args.name, ref)
    else:
        net = load_network(args.network)
        net_ref = Path(os.path.relpath(Path(args.network).resolve(), here.resolve()))
        text = config_template(args.name, net_ref.as_posix(), net, ref)
    if not found:
        where = Path(os.path.relpath((here / ref).resolve(), Path.cwd())).as_posix()
        sys.stderr.write(f"netsim: note: no {args.kind}.schema.json found; write it with "
                         f"`netsim schema {args.kind} --out {where}` for editor completion\n")
    if out is None:
        sys.stdout.write(text)
        return 0
    try:
        with open(out, "x", encoding="utf-8") as fh:  # exclusive: never overwrite
            fh.write(text)
    except FileExistsError:
        raise NetsimError("file exists; netsim new never overwrites: choose another --out "
                          "or remove it", file=str(out)) from None
    print(f"wrote {out}")
    return 0


def cmd_figures(args) -> int:
    from netsim.paper import make_paper
    from netsim.rundir import check_folder

    out = check_folder(args.out, "--out")
    from netsim.paper import find_configs

    configs = find_configs(args.configs)  # before anything is written
    options = {}
    if args.combined_scene is not None:
        options["scene"] = args.combined_scene
    if args.combined_size is not None:
        options["size"] = args.combined_size
    if args.combined_steps is not None:
        options["steps"] = args.combined_steps
    if args.combined_network is not None:
        options["network"] = args.combined_network
    if options and not args.combined:
        from netsim.errors import NetsimError

        raise NetsimError("--combined-scene, --combined-size, --combined-steps and "
                          "--combined-network need --combined",
                          key="--combined")
    result = make_paper(out, progress=not args.no_progress, configs=configs["experiment1"].parent,
                        combined=args.combined, combined_options=options)
    errs = dict(result["errors"])
    foe = errs.pop("foe")
    combined = errs.pop("combined", None)
    print(f"figure 4: FOE error {foe['error_px']:.3f} px")
    for name, e in errs.items():
        pr = f"precision/recall {e['precision']:.3f}/{e['recall']:.3f}"
        if e.get("truth") is None:  # tracks of the user's own: the estimate, not scored
            est = e.get("estimate", {})
            found = "no motion found" if "magnitude" not in est else (
                "omega (" + ", ".join(f"{x:.4f}" for x in est["omega"]) + "), |Omega| "
                f"{est['magnitude']:.6g} rad/frame")
            print(f"{name}: {found} (no truth to score against), "
                  + (pr + " against the labels" if e["precision"] == e["precision"]
                     else "no labels"))
            continue
        print(f"{name}: omega {e['omega_deg']:.4f} deg, |Omega| "
              f"{100 * e['magnitude_rel']:+.3f} %, v_T {100 * e['v_T_rel']:.3f} % of RMS "
              f"speed, {pr}")
    if combined is not None:
        from netsim.paper.combined_report import summary_line

        print(summary_line(combined))
    print(f"wrote {result['report']}, {result['html'].name} and {len(result['figures'])} "
          "figures in "
          f"{result['seconds']:.1f} s")
    return 0


# ------------------------------------------------------------- list, graph, --version


def _version() -> str:
    from netsim import __version__

    return f"netsim {__version__}"


def _add_list_and_graph(sub) -> None:
    sub.add_parser("list", help="list the shipped networks and configs with their "
                   "descriptions")
    g = sub.add_parser("graph", help="write a network's graph: populations as nodes, link "
                       "families as edges (GraphML, GEXF, PNG or SVG)")
    g.add_argument("path", metavar="NETWORK|CONFIG",
                   help="a network or config file, or the name of a shipped one")
    g.add_argument("--out", required=True, metavar="FILE",
                   help="the file to write: .graphml, .gexf, .png or .svg")
    g.add_argument("--units", action="store_true",
                   help="one node per unit and one edge per link instead (small networks)")
    g.add_argument("--max-units", type=_nonneg, default=None, metavar="N",
                   help="the most units --units draws (default: 2000)")
    g.add_argument("--set", dest="overrides", action="append", default=[], metavar="K=V",
                   help="override a config or network value by key path (repeatable)")


def cmd_list(args) -> int:
    from netsim.spec.config import load_config, load_network

    for kind in ("networks", "configs"):
        folder = shipped.shipped_dir() / kind
        names = shipped.shipped_names(kind)
        print(f"{kind} ({folder}):")
        width = max(map(len, names), default=0)
        for name in names:
            if kind == "networks":
                spec = load_network(folder / f"{name}.yaml")
                text = str(spec.raw.get("description") or "")
            else:
                exp = load_config(folder / f"{name}.yaml")
                text = str(exp.config.get("description") or "")
                text += f" [network {exp.network.name}]"
            print(f"  {name:<{width}}  {text.strip()}")
    return 0


def cmd_graph(args) -> int:
    from netsim.builder.builder import build
    from netsim.builder.graph import DEFAULT_MAX_UNITS, network_graph, unit_graph
    from netsim.experiment import simulator_for
    from netsim.spec.config import load_config, load_network, parse_set
    from netsim.viz.graph import GRAPH_SUFFIXES, save_graph

    out = Path(args.out)
    if out.suffix.lower() not in GRAPH_SUFFIXES:
        raise NetsimError(f"expected a file name ending {', '.join(GRAPH_SUFFIXES)}, found "
                          f"'{out.name}'", key="--out")
    if not out.parent.is_dir():
        raise NetsimError("folder does not exist", key="--out", file=str(out.parent))
    path = str(shipped.resolve(args.path))
    if _is_network(path):
        spec = load_network(path, [(*parse_set(o), ("--set", None)) for o in args.overrides])
        model = None
        if args.units:
            if any(p.kind == "retinotopic" and p.shape is None and spec.retina is None
                   for p in spec.populations.values()):
                raise NetsimError("the network takes its retina from the input; give a "
                                  "config that runs it, for --units", key="--units",
                                  file=path)
            model = build(spec)
    else:
        model = simulator_for(load_config(path, args.overrides)).model
        spec = model.spec
    if args.units:
        g = unit_graph(model, DEFAULT_MAX_UNITS if args.max_units is None else args.max_units)
    else:
        g = network_graph(spec, model=model)
    save_graph(g, out)
    print(f"wrote {out}: {g.number_of_nodes():,} nodes, {g.number_of_edges():,} edges")
    return 0
def cmd_sweep(args) -> int:
    from netsim.sweep.runner import run_sweep

    path = shipped.resolve_sweep(args.sweep)
    res = run_sweep(path, args.out, workers=args.workers, scheduler=args.scheduler,
                    address=args.address, progress=not args.no_progress,
                    plot_dir=args.plot_dir)
    rows = res["rows"]
    n_ok = sum(r["status"] == "ok" for r in rows)
    n_err = sum(r["status"] == "error" for r in rows)
    print(f"{res['out']}: {n_ok} of {res['n_points']} points finished ({res['ran']} ran now, "
          f"{res['skipped']} skipped as finished), {n_err} failed"
          + ("; interrupted: run again to finish" if res["interrupted"] else ""))
    for r in rows:
        if r["status"] == "error":
            print(f"  {r['point']}: {r['error']}")
    return 1 if res["interrupted"] or n_err else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
