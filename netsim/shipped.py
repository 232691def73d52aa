"""The networks and experiment configs that ship with netsim, found wherever it is installed.

In a checkout they are ``networks/`` and ``configs/`` at the repository root; a wheel
carries the same files as ``netsim/networks`` and ``netsim/configs`` (``setup.py``), side
by side, so a config's ``network: ../networks/NAME.yaml`` resolves in both.  The command
line takes a shipped file by its bare name: ``netsim run foe_plane``, ``netsim validate
horn_schunck``.
"""

from __future__ import annotations

import difflib
from pathlib import Path

from netsim.errors import NetsimError

KINDS = ("configs", "networks")
#: The shipped sweep files (``netsim sweep NAME``), a folder of the configs.
SWEEPS = "configs/sweeps"
#: The networks ``netsim figures --combined --combined-network`` runs
#: (:mod:`netsim.paper.combined_report`); here, so that the command line knows them
#: without importing the paper's modules.
COMBINED_NETWORKS = ("combined", "combined_velocity_pairs", "combined_warped",
                     "combined_fill")

_PACKAGE = Path(__file__).resolve().parent
_CHECKOUT = _PACKAGE.parent


def shipped_dir() -> Path:
    """The folder that holds the shipped ``configs/`` and ``networks/``.

    The checkout netsim runs from (a source tree or an editable install), else the
    installed package.

    Examples
    --------
    >>> root = shipped_dir()
    >>> (root / "configs" / "experiment1.yaml").is_file()
    True
    >>> (root / "networks" / "rigid_motion.yaml").is_file()
    True
    """
    if (_CHECKOUT / "configs").is_dir() and (_CHECKOUT / "networks").is_dir() and \
            (_CHECKOUT / "pyproject.toml").is_file():
        return _CHECKOUT
    return _PACKAGE


def shipped_names(kind: str = "configs") -> list[str]:
    """Names (file stems) of the shipped ``configs`` or ``networks``.

    Examples
    --------
    >>> "experiment2" in shipped_names("configs")
    True
    >>> "foe" in shipped_names("networks")
    True
    """
    if kind not in (*KINDS, SWEEPS):
        raise ValueError(f"kind must be one of {(*KINDS, SWEEPS)}, not {kind!r}")
    return sorted(p.stem for p in (shipped_dir() / kind).glob("*.yaml"))


def resolve(arg: str | Path, kinds: tuple[str, ...] = KINDS) -> Path:
    """``arg`` as a path: an existing file as it is; for a bare name such as ``foe_plane``
    (no folder, no suffix other than ``.yaml``) that is no file here, ``./foe_plane.yaml``
    if it exists, else the shipped file of that name (configs first); anything else
    unchanged, so that opening it reports it.  (A folder of that name, such as a run
    directory, does not hide the shipped file.)

    Raises
    ------
    NetsimError
        For a bare name that is neither a file here nor a shipped file (with the closest
        shipped names).

    Examples
    --------
    >>> resolve("tta_plane").relative_to(shipped_dir()).as_posix()
    'configs/tta_plane.yaml'
    >>> resolve("horn_schunck.yaml", kinds=("networks",)).name
    'horn_schunck.yaml'
    >>> resolve("no/such/file.yaml").as_posix()
    'no/such/file.yaml'
    >>> resolve("foe_plnae")
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: foe_plnae: file does not exist, ... (did you mean 'foe_plane', ...?)
    """
    path = Path(arg)
    if path.is_file() or len(path.parts) != 1 or path.suffix not in ("", ".yaml"):
        return path
    here = path.with_suffix(".yaml")
    if here.is_file():  # `netsim run mine` for ./mine.yaml: the user's own file wins
        return here
    for kind in kinds:
        candidate = shipped_dir() / kind / f"{path.stem}.yaml"
        if candidate.is_file():
            return candidate
    names = sorted({n for kind in kinds for n in shipped_names(kind)})
    close = difflib.get_close_matches(path.stem, names, n=3, cutoff=0.6)
    hint = f"did you mean {', '.join(repr(c) for c in close)}?" if close else \
        f"shipped: {', '.join(names)}"
    what = " or ".join(k.split("/")[-1].rstrip("s") for k in kinds)
    raise NetsimError(f"file does not exist, and no shipped {what} has that name; expected "
                      f"a YAML file or a shipped name ({hint})", file=str(arg))


def resolve_sweep(arg: str | Path) -> Path:
    """A sweep file argument as a path: as :func:`resolve`, with the shipped sweep files
    (``configs/sweeps``) for a bare name.

    Examples
    --------
    >>> resolve_sweep("noise_ratio").relative_to(shipped_dir()).as_posix()
    'configs/sweeps/noise_ratio.yaml'
    >>> resolve_sweep("noise_rato")
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: noise_rato: ... no shipped sweep has that name; ... \
(did you mean 'noise_ratio', ...?)
    """
    return resolve(arg, (SWEEPS,))
