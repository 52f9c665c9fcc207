#!/usr/bin/python3
"""Compare two msnav results files (docs/results-format.md, format_version 1).

    scripts/compare_results.py A.h5 B.h5 [--attr NAME]... [--ignore-field FIELD]...
                               [--maps] [--max-diffs N] [--quiet]

Equal means, exactly (bit for bit, NaN equal to NaN):
  - the root attribute config_hash (and each --attr NAME given);
  - the /trials table: same fields, same rows, every field equal except
    wall_time_s (and each --ignore-field);
  - the same set of per-trial groups /<experiment>/<world>/<strategy>/run_<r>/
    trial_<i> (or episode_<i>), each with equal trajectory and dominant_scale
    datasets (shape, type, values) and equal attributes;
  - with --maps, also every dataset and attribute under /maps and /worlds.

Exit status: 0 equal, 1 different (the first differences are printed on
stdout), 2 a file cannot be read or is not an msnav results file.

From Python (e.g. another test), with scripts/ on sys.path:
    from compare_results import compare_files
    diffs = compare_files("a.h5", "b.h5")   # [] when equal; raises CompareError
"""

import argparse
import sys

import h5py
import numpy as np

FILE_TYPE = "msnav-results"
TRIAL_DATASETS = ("trajectory", "dominant_scale")
DEFAULT_IGNORED_FIELDS = ("wall_time_s",)
KEY_FIELDS = ("world", "strategy", "run", "index")


class CompareError(Exception):
    """A file cannot be compared: unreadable, or not an msnav results file."""


class _Diffs:
    """Collects difference messages, keeping the first `limit` of them."""

    def __init__(self, limit):
        self.limit = limit
        self.items = []
        self.count = 0

    def add(self, message):
        self.count += 1
        if len(self.items) < self.limit:
            self.items.append(message)

    def full(self):
        return self.count >= self.limit


def _text(value):
    if isinstance(value, bytes):
        return value.rstrip(b"\0").decode("utf-8", "replace")
    if isinstance(value, np.ndarray) and value.dtype.kind in "SO":
        return [_text(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _short(value, width=120):
    s = repr(_text(value))
    return s if len(s) <= width else s[: width - 3] + "..."


def _bits(array):
    """A view of a numeric array's bits, so that NaN == NaN and -0.0 != 0.0."""
    array = np.ascontiguousarray(array)
    if array.dtype.kind in "fc":
        return array.view(np.dtype(f"u{array.dtype.itemsize}") if array.dtype.kind == "f"
                          else np.dtype(f"u{array.dtype.itemsize // 2}"))
    return array


def _stringy(value):
    return isinstance(value, (str, bytes)) or (
        isinstance(value, np.ndarray) and value.dtype.kind in "SOU")


def _values_equal(a, b):
    """Exact equality of two attribute values or arrays (strings decoded)."""
    if _stringy(a) or _stringy(b):
        return _text(a) == _text(b)
    a_arr, b_arr = np.asarray(a), np.asarray(b)
    return (a_arr.shape == b_arr.shape and a_arr.dtype == b_arr.dtype
            and np.array_equal(_bits(a_arr), _bits(b_arr)))


def _first_mismatch(a, b):
    """Index (tuple) of the first element where equal-shaped arrays a and b differ."""
    if a.dtype.kind in "SOU":
        neq = np.asarray(a != b)
    else:
        neq = _bits(a) != _bits(b)
    flat = np.flatnonzero(neq)
    if flat.size == 0:
        return None, 0
    return np.unravel_index(flat[0], a.shape), int(flat.size)


def _open(path):
    try:
        f = h5py.File(path, "r")
    except (OSError, ValueError) as e:
        raise CompareError(f"{path}: cannot open as HDF5: {e}") from e
    file_type = _text(f.attrs.get("file_type", b""))
    if file_type != FILE_TYPE:
        f.close()
        raise CompareError(f"{path}: not an msnav results file (file_type {file_type!r})")
    return f


def _compare_attrs(where, a_attrs, b_attrs, names, diffs):
    for name in names:
        in_a, in_b = name in a_attrs, name in b_attrs
        if not in_a or not in_b:
            diffs.add(f"{where}: attribute {name} only in {'A' if in_a else 'B'}"
                      if in_a or in_b else f"{where}: attribute {name} in neither file")
            continue
        if not _values_equal(a_attrs[name], b_attrs[name]):
            diffs.add(f"{where}: attribute {name} differs: A {_short(a_attrs[name])}"
                      f" B {_short(b_attrs[name])}")


def _row_key(row):
    return "/".join(str(_text(row[k])) for k in KEY_FIELDS)


def _compare_trials(fa, fb, ignored, diffs):
    if "trials" not in fa or "trials" not in fb:
        diffs.add("/trials missing in " + " and ".join(
            n for n, f in (("A", fa), ("B", fb)) if "trials" not in f))
        return 0
    ta, tb = fa["trials"][()], fb["trials"][()]
    names_a, names_b = ta.dtype.names or (), tb.dtype.names or ()
    if names_a != names_b:
        diffs.add(f"/trials fields differ: A {names_a} B {names_b}")
    if ta.shape != tb.shape:
        diffs.add(f"/trials has {ta.shape[0]} rows in A, {tb.shape[0]} in B")
        keys_a = {_row_key(r) for r in ta} if all(k in names_a for k in KEY_FIELDS) else set()
        keys_b = {_row_key(r) for r in tb} if all(k in names_b for k in KEY_FIELDS) else set()
        for key in sorted(keys_a - keys_b)[:5]:
            diffs.add(f"/trials row {key} only in A")
        for key in sorted(keys_b - keys_a)[:5]:
            diffs.add(f"/trials row {key} only in B")
        return ta.shape[0]
    fields = [n for n in names_a if n in names_b and n not in ignored]
    has_key = all(k in names_a for k in KEY_FIELDS)
    for field in fields:
        col_a, col_b = ta[field], tb[field]
        if col_a.dtype != col_b.dtype:
            diffs.add(f"/trials field {field} type differs: A {col_a.dtype} B {col_b.dtype}")
            continue
        if col_a.dtype.kind in "SU":
            neq = col_a != col_b
        else:
            neq = np.any((_bits(col_a) != _bits(col_b)).reshape(len(col_a), -1), axis=1)
        for i in np.flatnonzero(neq):
            where = f"row {i} ({_row_key(ta[i])})" if has_key else f"row {i}"
            diffs.add(f"/trials {where}: {field} A {_short(col_a[i])} B {_short(col_b[i])}")
            if diffs.full():
                return ta.shape[0]
    return ta.shape[0]


def _collect(f, roots_excluded):
    """{path: dataset} of every per-trial dataset, and {path: group} of their groups."""
    datasets, groups = {}, {}

    def visit(name, obj):
        if name.split("/", 1)[0] in roots_excluded:
            return
        if isinstance(obj, h5py.Dataset) and name.rsplit("/", 1)[-1] in TRIAL_DATASETS:
            datasets[name] = obj
            parent = name.rsplit("/", 1)[0]
            groups[parent] = obj.parent

    f.visititems(visit)
    return datasets, groups


def _compare_datasets(a, b, path, diffs):
    if a.shape != b.shape or a.dtype != b.dtype:
        diffs.add(f"/{path}: A {a.dtype}{list(a.shape)} B {b.dtype}{list(b.shape)}")
        return
    va, vb = a[()], b[()]
    if va.dtype.names:  # compound: compare field by field
        for field in va.dtype.names:
            idx, n = _first_mismatch(va[field], vb[field])
            if idx is not None:
                diffs.add(f"/{path}: field {field} differs in {n} element(s), first at "
                          f"{tuple(int(i) for i in idx)}")
        return
    if va.shape == ():
        if not _values_equal(va, vb):
            diffs.add(f"/{path}: A {_short(va)} B {_short(vb)}")
        return
    idx, n = _first_mismatch(va, vb)
    if idx is not None:
        at = tuple(int(i) for i in idx)
        shown = f"A {_short(va[at])} B {_short(vb[at])}"
        if va.ndim == 2 and va.shape[1] <= 8:  # e.g. a trajectory row x, y, heading
            shown += f" (row {at[0]}: A {va[at[0]].tolist()} B {vb[at[0]].tolist()})"
        diffs.add(f"/{path}: {n} element(s) differ, first at {at}: {shown}")


def _compare_trial_data(fa, fb, diffs):
    excluded = ("trials", "maps", "worlds")
    da, ga = _collect(fa, excluded)
    db, gb = _collect(fb, excluded)
    for path in sorted(set(da) - set(db))[:10]:
        diffs.add(f"/{path} only in A")
    for path in sorted(set(db) - set(da))[:10]:
        diffs.add(f"/{path} only in B")
    for path in sorted(set(ga) & set(gb)):
        names = sorted(set(ga[path].attrs) | set(gb[path].attrs))
        _compare_attrs(f"/{path}", ga[path].attrs, gb[path].attrs, names, diffs)
        if diffs.full():
            return len(da)
    for path in sorted(set(da) & set(db)):
        _compare_datasets(da[path], db[path], path, diffs)
        if diffs.full():
            break
    return len(da)


def _compare_tree(fa, fb, root, diffs):
    """Every dataset and attribute under /root (for /maps and /worlds)."""
    if root not in fa and root not in fb:
        return
    if (root in fa) != (root in fb):
        diffs.add(f"/{root} only in {'A' if root in fa else 'B'}")
        return
    items_a, items_b = {}, {}
    fa[root].visititems(lambda n, o: items_a.__setitem__(n, o))
    fb[root].visititems(lambda n, o: items_b.__setitem__(n, o))
    for name in sorted(set(items_a) ^ set(items_b))[:10]:
        diffs.add(f"/{root}/{name} only in {'A' if name in items_a else 'B'}")
    for name in [""] + sorted(set(items_a) & set(items_b)):
        path = f"{root}/{name}" if name else root
        a, b = fa[path], fb[path]
        if isinstance(a, h5py.Dataset) != isinstance(b, h5py.Dataset):
            diffs.add(f"/{path}: a dataset in one file, a group in the other")
            continue
        _compare_attrs(f"/{path}", a.attrs, b.attrs, sorted(set(a.attrs) | set(b.attrs)), diffs)
        if isinstance(a, h5py.Dataset):
            _compare_datasets(a, b, path, diffs)
        if diffs.full():
            return


def compare_files(path_a, path_b, attrs=(), ignore_fields=(), maps=False, max_diffs=20,
                  summary=None):
    """Differences between two msnav results files, as messages ([] when equal).

    attrs: root attributes compared besides config_hash. ignore_fields: /trials
    fields left out besides wall_time_s. maps: also compare /maps and /worlds.
    summary: a dict that receives the counts compared. Raises CompareError when
    a file cannot be read or is not an msnav results file."""
    diffs = _Diffs(max_diffs)
    fa = _open(path_a)
    try:
        fb = _open(path_b)
    except CompareError:
        fa.close()
        raise
    with fa, fb:
        names = ["config_hash"] + [a for a in attrs if a != "config_hash"]
        _compare_attrs("/", fa.attrs, fb.attrs, names, diffs)
        ignored = set(DEFAULT_IGNORED_FIELDS) | set(ignore_fields)
        n_rows = _compare_trials(fa, fb, ignored, diffs)
        n_data = 0 if diffs.full() else _compare_trial_data(fa, fb, diffs)
        if maps and not diffs.full():
            _compare_tree(fa, fb, "maps", diffs)
            _compare_tree(fa, fb, "worlds", diffs)
    if summary is not None:
        summary.update(rows=n_rows, datasets=n_data, differences=diffs.count)
    messages = list(diffs.items)
    if diffs.count > len(messages):
        messages.append(f"... (more differences not shown; --max-diffs {max_diffs} reached)")
    return messages


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Compare two msnav results files exactly (wall_time_s excepted).")
    parser.add_argument("a", help="first results file")
    parser.add_argument("b", help="second results file")
    parser.add_argument("--attr", action="append", default=[], metavar="NAME",
                        help="also compare this root attribute (repeatable)")
    parser.add_argument("--ignore-field", action="append", default=[], metavar="FIELD",
                        help="also leave this /trials field out (repeatable)")
    parser.add_argument("--maps", action="store_true",
                        help="also compare everything under /maps and /worlds")
    parser.add_argument("--max-diffs", type=int, default=20, metavar="N",
                        help="differences to print at most (default 20)")
    parser.add_argument("--quiet", action="store_true", help="print nothing when equal")
    args = parser.parse_args(argv)
    summary = {}
    try:
        diffs = compare_files(args.a, args.b, attrs=args.attr, ignore_fields=args.ignore_field,
                              maps=args.maps, max_diffs=max(1, args.max_diffs), summary=summary)
    except CompareError as e:
        print(f"compare_results: {e}", file=sys.stderr)
        return 2
    if diffs:
        print(f"compare_results: {args.a} and {args.b} differ:")
        for d in diffs:
            print(f"  {d}")
        return 1
    if not args.quiet:
        print(f"compare_results: equal ({summary['rows']} trial rows, "
              f"{summary['datasets']} trial datasets): {args.a} {args.b}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
