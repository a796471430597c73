"""CSV rows of feeder operating points (`afsd-dem feeder --json` objects), shared by the feeder DEM
bench scripts (dem-sweep.sh, dem-sensitivity.sh)."""


def cell(value):
    """A CSV cell: booleans as 1/0, floats to 6 significant digits."""
    if isinstance(value, bool):
        return str(int(value))
    return f"{value:.6g}" if isinstance(value, float) else str(value)


def write_csv(path, cols, rows):
    """Writes `rows` (dicts) with the header `cols`, one row per dict, in order."""
    with open(path, "w") as f:
        f.write(",".join(cols) + "\n")
        for row in rows:
            f.write(",".join(cell(row[c]) for c in cols) + "\n")
