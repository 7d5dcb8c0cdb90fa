"""A generated block of a markdown page, between the lines '<!-- NAME: begin -->' and
'<!-- NAME: end -->', replaced in place by a command's output (`--into FILE` of
scripts/paper_study.py and scripts/timestep_study.py); the rest of the page is unchanged."""
import contextlib
import io
import os


def markers(name):
    return f"<!-- {name}: begin -->", f"<!-- {name}: end -->"


def check(path, name):
    """None if the page has the block's markers once each, in order; else why not."""
    begin, end = markers(name)
    with open(path) as fh:
        text = fh.read()
    if text.count(begin) != 1 or text.count(end) != 1 or text.index(begin) > text.index(end):
        return f"--into {path}: needs one line '{begin}' before one '{end}'"
    return None


def into(path, name, produce):
    """Run produce() with its standard output captured, then write that output between the
    page's markers (a temporary file renamed over it). Returns what produce() returned."""
    begin, end = markers(name)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        result = produce()
    with open(path) as fh:
        text = fh.read()
    head, rest = text.split(begin, 1)
    tail = rest.split(end, 1)[1]
    with open(path + ".tmp", "w") as fh:
        fh.write(head + begin + "\n" + out.getvalue().strip("\n") + "\n" + end + tail)
    os.replace(path + ".tmp", path)
    return result
