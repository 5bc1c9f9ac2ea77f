"""Reading and writing protogal's CSV tables ('#' comment lines, one line of column names)
and writing outputs atomically, for the pipelines' plot and table scripts."""
import csv
import os


def _number(text):
    try:
        return float(text)
    except ValueError:
        return text


def read(path):
    """Returns (comments, columns, rows); cells are floats where they parse as numbers."""
    comments, columns, rows = [], None, []
    with open(path) as f:
        for line in f:
            line = line.rstrip("\n")
            if not line:
                continue
            if line.startswith("#"):
                comments.append(line[1:].strip())
            else:
                cells = next(csv.reader([line]))
                if columns is None:
                    columns = cells
                else:
                    rows.append([_number(x) for x in cells])
    if columns is None:
        raise SystemExit(f"{path}: no header line of column names")
    return comments, columns, rows


def column(path, name):
    _, columns, rows = read(path)
    if name not in columns:
        raise SystemExit(f"{path}: no column '{name}' (has {', '.join(columns)})")
    i = columns.index(name)
    return [r[i] for r in rows]


def header_value(path, key):
    """The number on a machine-readable comment line '# KEY: VALUE' (e.g. '# time: 0.8')."""
    for c in read(path)[0]:
        name, sep, value = c.partition(":")
        if sep and name.strip() == key:
            return float(value)
    raise SystemExit(f"{path}: no '# {key}: VALUE' header line")


def write(path, comments, columns, rows):
    """Writes a table atomically: the file appears complete or not at all."""
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w", newline="") as f:
        for c in comments:
            f.write(f"# {c}\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(columns)
        for r in rows:
            w.writerow([x if isinstance(x, str) else f"{x:.6g}" for x in r])
    os.replace(tmp, path)


def save_figure(fig, path):
    """Saves a matplotlib figure atomically as PNG."""
    tmp = f"{path}.tmp.{os.getpid()}.png"
    fig.savefig(tmp, dpi=120, bbox_inches="tight")
    os.replace(tmp, path)
