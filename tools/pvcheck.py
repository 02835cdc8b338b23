"""Check that ParaView reads a nigori XDMF field series (run with pvpython, ParaView 5.11).

Usage: pvpython tools/pvcheck.py OUT/fields/fields.xmf

Opens the file with OpenDataFile (an absolute path: ParaView's Xdmf3 reader mis-resolves bare
file names), updates the pipeline at every time step and prints the time steps, the number of
points and cells, and each point array with its number of components. Exits with 1 if the file
cannot be opened or a time step has no points or no arrays.
"""
import os
import sys

from paraview.simple import OpenDataFile


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    path = os.path.abspath(argv[1])
    if not os.path.isfile(path):
        print(f"error: no such file: {path}", file=sys.stderr)
        return 1
    reader = OpenDataFile(path)
    if reader is None:
        print(f"error: ParaView has no reader for {path}", file=sys.stderr)
        return 1
    print(f"file: {path}")
    print(f"reader: {reader.GetXMLName()}")
    values = reader.TimestepValues  # a VectorProperty, a plain number for one step, or None
    try:
        times = [float(t) for t in values]
    except TypeError:
        times = [] if values is None else [float(values)]
    print(f"time steps ({len(times)}): {', '.join(f'{t:g}' for t in times)}")

    ok = True
    for t in times or [None]:
        # The proxy's own method: simple.UpdatePipeline(time=0.0) ignores a zero time.
        if t is None:
            reader.UpdatePipeline()
        else:
            reader.UpdatePipeline(t)
        info = reader.GetDataInformation()
        points, cells = info.GetNumberOfPoints(), info.GetNumberOfCells()
        arrays = [(a.GetName(), a.GetNumberOfComponents()) for a in reader.PointData]
        label = "-" if t is None else f"{t:g}"
        print(f"t = {label}: {points} points, {cells} cells, {info.GetDataSetTypeAsString()}")
        print("  point arrays: " + ", ".join(f"{n} ({c})" for n, c in arrays))
        if points == 0 or not arrays:
            print(f"error: nothing read at t = {label}", file=sys.stderr)
            ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
