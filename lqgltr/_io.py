"""Atomic, deterministic file output for the command-line edge.

Every file lqgltr writes goes through this module, so that

* a run that fails leaves the output directory exactly as it was (no half-written report), and
  a single file is either the old one or the complete new one (:func:`atomic_write_bytes`:
  temporary name in the same directory, then ``rename(2)``);
* the same inputs give byte-identical files (sorted JSON keys, shortest round-trip float
  representation, ``null`` for NaN, zip archives with fixed timestamps).

:func:`atomic_output_dir` stages all files of a directory and publishes them in one step; the
publication rules (symbolic links, ``--out .``, concurrent writers, leftovers of killed runs)
are in :mod:`lqgltr._atomic`, whose primitives are re-exported here.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import io
import json
import math
import os
import re
import zipfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from lqgltr._atomic import (
    atomic_create_text,
    atomic_output_dir,
    atomic_write_bytes,
    atomic_write_text,
    clean_stale,
)
from lqgltr._paths import regular_file
from lqgltr.errors import InputError

__all__ = [
    "CANONICAL_DIGITS",
    "FIGURE_RESOLUTION",
    "atomic_create_text",
    "atomic_output_dir",
    "atomic_write_bytes",
    "atomic_write_text",
    "canonical_svg_ids",
    "clean_stale",
    "dumps_json",
    "figure_bytes",
    "read_json_object",
    "round_figure_data",
    "save_figure",
    "silence_stdout",
    "to_jsonable",
    "write_json",
    "write_npz",
]


def _round_sig(x: float, digits: int | None) -> float:
    if digits is None or x == 0.0:
        return x
    return float(f"{x:.{digits}g}")


def _clean(arr: np.ndarray, rel: float) -> np.ndarray:
    """Zero the entries of a float array that are round-off relative to its largest entry."""
    if arr.dtype.kind not in "fc" or arr.size == 0:
        return arr
    finite = np.isfinite(arr)
    if not finite.any():
        return arr
    scale = float(np.abs(arr[finite]).max())
    out = arr.copy()
    if arr.dtype.kind == "c":
        re, im = out.real.copy(), out.imag.copy()
        re[np.abs(re) <= rel * scale] = 0.0
        im[np.abs(im) <= rel * scale] = 0.0
        return re + 1j * im
    out[finite & (np.abs(out) <= rel * scale)] = 0.0
    return out


def to_jsonable(obj: Any, *, digits: int | None = None, clean: float | None = None) -> Any:
    """Convert ``obj`` to plain JSON types, deterministically.

    numpy arrays become (nested) lists, numpy scalars Python numbers, complex numbers
    ``{"re": x, "im": y}``, NaN ``None`` (JSON ``null``; there is no NaN literal), infinities
    the strings ``"inf"`` and ``"-inf"``, ``-0.0`` becomes ``0.0``, tuples lists, paths strings,
    enums their value, dataclasses and objects with ``to_json_dict()`` / ``to_dict()`` their
    dictionaries. ``digits`` rounds floats to that many significant digits; ``clean`` zeroes the
    entries of each 2-D array (matrix) whose magnitude is at most ``clean`` times the matrix's
    largest entry (round-off such as ``1e-17`` in a gain matrix, which differs from one BLAS
    build to another). Vectors (a rho sweep spanning many decades, poles) are never cleaned.

    Raises
    ------
    TypeError
        For an object of any other type (so nothing is silently written as ``repr``).
    """
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        if math.isnan(x):
            return None
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        x = _round_sig(x, digits)
        return 0.0 if x == 0.0 else x
    if isinstance(obj, (complex, np.complexfloating)):
        return {"re": to_jsonable(obj.real, digits=digits, clean=clean), "im": to_jsonable(obj.imag, digits=digits, clean=clean)}
    if isinstance(obj, np.ndarray):
        if clean is not None and obj.ndim == 2:
            obj = _clean(obj, clean)
        return [to_jsonable(v, digits=digits, clean=clean) for v in obj] if obj.ndim else to_jsonable(obj.item(), digits=digits, clean=clean)
    if isinstance(obj, Mapping):
        out = {}
        for k, v in obj.items():
            key = k.value if isinstance(k, enum.Enum) else k
            if not isinstance(key, (str, int, float, bool)):
                raise TypeError(f"obj: JSON keys must be str, got {type(k).__name__}")
            out[str(key)] = to_jsonable(v, digits=digits, clean=clean)
        return out
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v, digits=digits, clean=clean) for v in obj]
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if isinstance(obj, enum.Enum):
        return to_jsonable(obj.value, digits=digits, clean=clean)
    for meth in ("to_json_dict", "to_dict"):
        fn = getattr(obj, meth, None)
        if callable(fn):
            return to_jsonable(fn(), digits=digits, clean=clean)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return to_jsonable({f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}, digits=digits, clean=clean)
    raise TypeError(f"obj: cannot write {type(obj).__name__} as JSON")


def _is_scalar(x: Any) -> bool:
    return not isinstance(x, (dict, list))


def _dump(obj: Any, level: int) -> str:
    pad = "  " * level
    if isinstance(obj, dict):
        if not obj:
            return "{}"
        if len(obj) <= 2 and all(_is_scalar(v) for v in obj.values()):  # e.g. {"im": .., "re": ..}
            return "{" + ", ".join(f"{json.dumps(k, ensure_ascii=False)}: {_dump(obj[k], level)}" for k in sorted(obj)) + "}"
        items = [f"{pad}  {json.dumps(k, ensure_ascii=False)}: {_dump(obj[k], level + 1)}" for k in sorted(obj)]
        return "{\n" + ",\n".join(items) + f"\n{pad}}}"
    if isinstance(obj, list):
        if all(_is_scalar(v) for v in obj):  # vectors and matrix rows stay on one line
            return "[" + ", ".join(_dump(v, level) for v in obj) + "]"
        items = [f"{pad}  {_dump(v, level + 1)}" for v in obj]
        return "[\n" + ",\n".join(items) + f"\n{pad}]"
    return json.dumps(obj, allow_nan=False, ensure_ascii=False)


def dumps_json(obj: Any, *, digits: int | None = None, clean: float | None = None) -> str:
    """Deterministic JSON text of ``obj``: sorted keys, 2-space indent, every list of scalars
    (a vector, a matrix row) and every small scalar mapping (a complex number) on one line,
    trailing newline. See :func:`to_jsonable` for the conversions."""
    return _dump(to_jsonable(obj, digits=digits, clean=clean), 0) + "\n"


#: Largest JSON file read back (a campaign summary of the paper's study is about 0.2 MB).
JSON_MAX_BYTES = 64 * 1024 * 1024


def read_json_object(path: str | os.PathLike[str], field: str = "path", *,
                     max_bytes: int = JSON_MAX_BYTES) -> dict[str, Any]:
    """Read a JSON file that must hold an object.

    Raises
    ------
    InputError
        ``<field>: ...`` when the file is missing, not a regular file (a FIFO, a device),
        larger than ``max_bytes``, unreadable, not valid JSON, or holds no object.
    """
    p = Path(path)
    try:
        regular_file(p, field, max_bytes=max_bytes)
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(field, f"{p} not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(field, f"{p} cannot be read ({exc})") from None
    except json.JSONDecodeError as exc:
        raise InputError(field, f"{p} is not valid JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(data, dict):
        raise InputError(field, f"{p} must hold a JSON object, got {type(data).__name__}")
    return data


def write_json(path: str | os.PathLike[str], obj: Any, *, digits: int | None = None,
               clean: float | None = None) -> Path:
    """Write ``obj`` as deterministic JSON (see :func:`dumps_json`), atomically, and return the
    path."""
    return atomic_write_text(path, dumps_json(obj, digits=digits, clean=clean))


#: Timestamp stored for every member of the archives written by :func:`write_npz`.
_ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)


def write_npz(path: str | os.PathLike[str], arrays: Mapping[str, Any], *, compress: bool = True) -> Path:
    """Write a NumPy ``.npz`` archive whose bytes depend only on ``arrays``.

    :func:`numpy.savez` stamps every member with the current time, so two identical runs give
    different files; here members are written in sorted key order with a fixed timestamp.
    The result loads with :func:`numpy.load`. The archive is built in memory and written
    atomically (:func:`atomic_write_bytes`).

    Raises
    ------
    ValueError
        If a key is not a non-empty string or a value is an object array.
    """
    method = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", compression=method) as zf:
        for key in sorted(arrays):
            if not isinstance(key, str) or not key:
                raise InputError("arrays", f"keys must be non-empty strings, got {key!r}")
            arr = np.asanyarray(arrays[key])
            if arr.dtype == object:
                raise InputError(f"arrays.{key}", "object arrays cannot be stored")
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.ascontiguousarray(arr), allow_pickle=False)
            info = zipfile.ZipInfo(f"{key}.npy", date_time=_ZIP_EPOCH)
            info.compress_type = method
            info.external_attr = 0o644 << 16
            zf.writestr(info, buf.getvalue())
    return atomic_write_bytes(path, out.getvalue())


#: rcParams that make matplotlib's SVG output depend only on the figure (fixed clip-path/id salt).
_SVG_RC = {"svg.hashsalt": "lqgltr", "svg.fonttype": "path"}

#: Significant digits of every number lqgltr writes that is computed through BLAS and compared
#: byte for byte (``design.json``, ``campaign/summary.json``). Round-off differs between BLAS
#: kernels (``OPENBLAS_CORETYPE``) and CPUs by up to ~1e-8 relative in the poles, gains and margins
#: of the shipped studies (measured: 5e-9 at most, the location of a disk-margin minimum aside);
#: at 6 digits such noise changes a printed digit only when a value sits within 1e-8 of a rounding
#: boundary.
CANONICAL_DIGITS = 6

#: Resolution of figure data: each coordinate is rounded to ``10**floor(log10(span)) * 1e-3``
#: (``span`` the axis's extent, in decades on a log axis), i.e. 1e-4 ... 1e-3 of the axis: 0.03 to
#: 0.3 pt on a 300 pt axis, below a line's width and a printer's dot. Finer grids were tried: the
#: high-rho loops of the shipped studies carry round-off of up to 2e-5 dB, and on their 1400-point
#: curves a 1e-4 grid still let one point in a thousand change from one BLAS kernel to another.
FIGURE_RESOLUTION = 1e-3

#: Ids matplotlib derives from a hash of full-precision floats (clip paths ``p<hash>``, markers
#: ``m<hash>``, hatches ``h<hash>``, path collections ``C<i>_<j>_<hash>``, images): they change
#: with the last bits of the data.
_HASH_ID = re.compile(r"^(?P<pre>[A-Za-z0-9_]*?)(?P<hash>[0-9a-f]{10})$")


def canonical_svg_ids(svg: str, prefix: str = "") -> str:
    """``svg`` with every hash-derived element id replaced by a number in order of appearance.

    matplotlib names clip paths, markers and hatches after a hash of their full-precision
    coordinates (``svg.hashsalt`` fixes only the salt), so a last-bit difference in a clip box
    renames the id and every reference to it. Here they become ``<kind>n1``, ``<kind>n2``, ...
    (``prefix`` prepended to every id, hashed or not, when given), numbered in the order in which
    they first occur in the document, a function of the figure's structure only.
    """
    ids = list(dict.fromkeys(re.findall(r'\bid="([^"]+)"', svg)))
    if not ids:
        return svg
    new: dict[str, str] = {}
    count = 0
    for i in ids:
        m = _HASH_ID.match(i)
        if m:
            count += 1
            new[i] = f"{prefix}{m.group('pre')}n{count}"
        elif prefix:
            new[i] = f"{prefix}{i}"
    if not new:
        return svg
    pattern = re.compile(
        r'(\bid="|url\(#|xlink:href="#|href="#)(' + "|".join(re.escape(i) for i in sorted(new, key=len, reverse=True)) + r')(?=["\)])'
    )
    return pattern.sub(lambda m: m.group(1) + new[m.group(2)], svg)


def _axis_rounder(ax: Any, which: str) -> Callable[[np.ndarray], np.ndarray] | None:
    """Rounding of one axis's data coordinates to :data:`FIGURE_RESOLUTION` of its span (or None)."""
    scale = ax.get_xscale() if which == "x" else ax.get_yscale()
    lo, hi = ax.get_xlim() if which == "x" else ax.get_ylim()
    if scale == "log":
        if not (lo > 0 and hi > 0):
            return None
        lo, hi = math.log10(lo), math.log10(hi)
    elif scale != "linear":
        return None
    span = abs(hi - lo)
    if not math.isfinite(span) or span == 0.0:
        return None
    step = 10.0 ** math.floor(math.log10(span)) * FIGURE_RESOLUTION

    def rnd(v: np.ndarray) -> np.ndarray:
        v = np.asarray(v, dtype=float)
        out = v.copy()
        if scale == "log":
            ok = np.isfinite(v) & (v > 0)
            out[ok] = 10.0 ** (np.round(np.log10(v[ok]) / step) * step)
        else:
            ok = np.isfinite(v)
            out[ok] = np.round(v[ok] / step) * step
        out[out == 0.0] = 0.0  # no -0.0
        return out

    return rnd


def _as_float(v: np.ndarray) -> np.ndarray:
    return np.asarray(v, dtype=float)


def _round_points(xy: np.ndarray, t: Any, *, fx: Callable[[np.ndarray], np.ndarray],
                  fy: Callable[[np.ndarray], np.ndarray], data: Any, xaxis: Any, yaxis: Any) -> np.ndarray | None:
    """A copy of the points ``xy`` (shape ``(k, 2)``) drawn with transform ``t``, rounded by the
    axis rounders ``fx``, ``fy`` where ``t`` is the axes' data transform (both coordinates) or its
    x- or y-axis blend (that coordinate); None for points in other coordinates."""
    xy = np.array(xy, dtype=float, copy=True)
    if xy.ndim != 2 or xy.shape[1] != 2:
        return None
    if t is data or t == data:
        xy[:, 0], xy[:, 1] = fx(xy[:, 0]), fy(xy[:, 1])
    elif t is xaxis:
        xy[:, 0] = fx(xy[:, 0])
    elif t is yaxis:
        xy[:, 1] = fy(xy[:, 1])
    else:
        return None
    return xy


def round_figure_data(fig: Any) -> Any:
    """Round, in place, the data of every axes of ``fig`` to what is drawn; return ``fig``.

    The view limits are fixed (autoscaled from the data first) and rounded, then the data
    coordinates of lines, filled areas, scatter points, bars, polygons and annotations drawn in
    data coordinates are rounded to :data:`FIGURE_RESOLUTION` of the axis span (in decades on a
    log axis). The grid is a power of ten, so a last-bit difference in the data (another BLAS
    kernel) leaves every drawn coordinate, the path simplification and hence the PNG and SVG
    bytes unchanged unless a value sits within round-off of a grid midpoint.
    """
    for ax in fig.axes:
        rx, ry = _axis_rounder(ax, "x"), _axis_rounder(ax, "y")
        if rx is None and ry is None:
            continue
        fx, fy = rx or _as_float, ry or _as_float
        if ax.get_aspect() != "auto" and ax.get_adjustable() == "datalim":
            # a fixed data aspect met by moving the limits: take the limits it asks for now, and
            # let the box meet it from here on, so that the rounded limits below are the drawn ones
            # (matplotlib would otherwise drop fixed limits at draw time, and warn)
            ax.apply_aspect()
            ax.set_adjustable("box")
        for setter, getter, f in ((ax.set_xlim, ax.get_xlim, fx), (ax.set_ylim, ax.get_ylim, fy)):
            setter(*(float(v) for v in f(np.array(getter()))))
        pts = functools.partial(_round_points, fx=fx, fy=fy, data=ax.transData,
                                xaxis=ax.get_xaxis_transform(), yaxis=ax.get_yaxis_transform())

        for line in ax.lines:
            try:  # the unit-converted data (dates, categories become floats)
                x = np.asarray(line.get_xdata(orig=False), dtype=float).ravel()
                y = np.asarray(line.get_ydata(orig=False), dtype=float).ravel()
            except (TypeError, ValueError):
                continue
            xy = pts(np.column_stack([x, y]), line.get_transform()) if x.size == y.size else None
            if xy is not None:
                line.set_data(xy[:, 0], xy[:, 1])
        for coll in ax.collections:
            offs = coll.get_offsets()
            if len(offs):
                xy = pts(offs, coll.get_offset_transform())
                if xy is not None:
                    coll.set_offsets(xy)
            t = coll.get_transform()
            for path in coll.get_paths():
                if getattr(path, "_readonly", False) or path.vertices.size == 0:
                    continue
                xy = pts(path.vertices, t)
                if xy is not None:
                    path.vertices = xy
        for patch in ax.patches:
            kind = type(patch).__name__
            if kind == "Rectangle":  # bars
                x0, y0 = patch.get_x(), patch.get_y()
                xy = pts(np.array([[x0, y0], [x0 + patch.get_width(), y0 + patch.get_height()]]),
                         patch.get_data_transform())
                if xy is not None:
                    patch.set_bounds(xy[0, 0], xy[0, 1], xy[1, 0] - xy[0, 0], xy[1, 1] - xy[0, 1])
            elif kind == "Polygon":
                xy = pts(patch.get_xy(), patch.get_data_transform())
                if xy is not None:
                    patch.set_xy(xy)
        for text in ax.texts:
            xy = pts(np.array([text.get_position()]), text.get_transform())
            if xy is not None:
                text.set_position((float(xy[0, 0]), float(xy[0, 1])))
            if hasattr(text, "xy") and getattr(text, "xycoords", None) == "data":
                xy = pts(np.array([text.xy]), ax.transData)
                if xy is not None:
                    text.xy = (float(xy[0, 0]), float(xy[0, 1]))
    return fig


#: Metadata of each format :func:`figure_bytes` writes: no creation date, no software version.
_FIGURE_METADATA: dict[str, dict[str, Any]] = {
    "png": {"Software": None},
    "svg": {"Date": None, "Creator": None},
    "pdf": {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": None},
}


def figure_bytes(fig: Any, formats: tuple[str, ...] = ("png", "svg"), *, dpi: int = 150) -> dict[str, bytes]:
    """The bytes of a matplotlib figure in each of ``formats``, byte-reproducibly.

    The creation date and software version are left out of the metadata, the figure's data is
    rounded to what is drawn (:func:`round_figure_data`, in place) and the SVG's hash-derived
    ids are numbered in order (:func:`canonical_svg_ids`), so an unchanged figure gives identical
    bytes, whatever the last bits of its data.

    The figure's layout engine (constrained layout) runs once: the first format is drawn as it
    would be alone (the SVG if asked for, so its bytes are those of an SVG saved by itself), and
    the others keep the positions that draw found (the layout is in figure fractions and points,
    independent of the dpi), which saves a third of each further format's drawing time; the
    engine is put back afterwards.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    formats : tuple of {"png", "svg", "pdf"}
    dpi : int
        Resolution of the raster formats [dots per inch].

    Returns
    -------
    dict
        Format -> bytes, in the order of ``formats``.
    """
    import matplotlib

    for fmt in formats:
        if fmt not in _FIGURE_METADATA:
            raise InputError("formats", f"unsupported figure format {fmt!r}")
    round_figure_data(fig)
    order = sorted(dict.fromkeys(formats), key=lambda f: f != "svg")  # the SVG first: laid out alone
    engine = fig.get_layout_engine()
    out: dict[str, bytes] = {}
    try:
        for k, fmt in enumerate(order):
            if k == 1 and engine is not None:
                fig.set_layout_engine("none")  # keep the positions the first draw solved
            buf = io.BytesIO()
            with matplotlib.rc_context(_SVG_RC):
                fig.savefig(buf, format=fmt, dpi=dpi, metadata=_FIGURE_METADATA[fmt])
            data = buf.getvalue()
            if fmt == "svg":
                data = canonical_svg_ids(data.decode("utf-8")).encode("utf-8")
            out[fmt] = data
    finally:
        if engine is not None and fig.get_layout_engine() is not engine:
            fig.set_layout_engine(engine)
    return {fmt: out[fmt] for fmt in formats}


def save_figure(fig: Any, stem: str | os.PathLike[str], formats: tuple[str, ...] = ("png", "svg"), *, dpi: int = 150) -> list[str]:
    """Save a matplotlib figure as ``stem.<fmt>`` for each format, byte-reproducibly
    (:func:`figure_bytes`: rounded data, no date, the layout solved once), atomically.

    Returns
    -------
    list of str
        The file names written.
    """
    stem = Path(stem)
    names = []
    for fmt, data in figure_bytes(fig, formats, dpi=dpi).items():
        path = stem.with_name(f"{stem.name}.{fmt}")
        atomic_write_bytes(path, data)
        names.append(path.name)
    return names


def silence_stdout() -> None:
    """Point the process's stdout at /dev/null, so that the interpreter's final flush cannot fail
    again after the reader of a pipe left (Python docs, "Note on SIGPIPE" in :mod:`signal`)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.close(devnull)
    except OSError:  # nothing to flush into: the descriptor is gone already
        pass
