"""Checks that ParaView itself reads a unisph run (design.md: "The check is ParaView itself").

usage: pvpython check_paraview.py <run.pvd> <run.xmf> <expected point count> <array,array,...>

Opens the .pvd with PVDReader and the .xmf with XDMFReader (and Xdmf3ReaderS when this
ParaView has it), steps every reader through every time step, and checks at each one: the
point count, one vertex cell per point, every expected point array present, finite positions,
and that all readers return the same positions and arrays (the two formats are written from
the same frames). The time steps of all readers must match. Paths are made absolute: ParaView's
XDMF readers crash on relative paths. Needs no display. Exits 1 with a message on any
mismatch, 2 on bad usage; prints one summary line on success.
"""
import math
import os
import sys


def fail(message):
    print("check_paraview: FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def leaves(data):
    """The datasets of `data` (a dataset, or every leaf of a composite dataset)."""
    if not data.IsA("vtkCompositeDataSet"):
        return [data]
    out = []
    it = data.NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        out.append(it.GetCurrentDataObject())
        it.GoToNextItem()
    return out


def as_list(times):
    if times is None:
        return []
    if isinstance(times, (int, float)):
        return [float(times)]
    return [float(t) for t in times]


def snapshot(name, reader, t, expected_n, names):
    """Updates `reader` at time t, checks it, and returns (points, {array: values})."""
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy

    reader.UpdatePipeline(t)
    parts = [d for d in leaves(reader.GetClientSideObject().GetOutputDataObject(0))
             if d is not None and d.GetNumberOfPoints() > 0]
    where = "%s at t=%r" % (name, t)
    n = sum(d.GetNumberOfPoints() for d in parts)
    if n != expected_n:
        fail("%s: %d points, expected %d" % (where, n, expected_n))
    cells = sum(d.GetNumberOfCells() for d in parts)
    if cells != expected_n:
        fail("%s: %d cells, expected one vertex cell per point (%d)" % (where, cells, expected_n))
    if n == 0:
        return np.zeros((0, 3)), {}
    points = np.concatenate([vtk_to_numpy(d.GetPoints().GetData()) for d in parts])
    if not np.all(np.isfinite(points)):
        fail("%s: non-finite positions" % where)
    arrays = {}
    for a in names:
        found = [d.GetPointData().GetArray(a) for d in parts]
        if any(f is None for f in found):
            have = [parts[0].GetPointData().GetArrayName(i)
                    for i in range(parts[0].GetPointData().GetNumberOfArrays())]
            fail("%s: no point array '%s' (has: %s)" % (where, a, ", ".join(have)))
        arrays[a] = np.concatenate([vtk_to_numpy(f) for f in found])
    return points, arrays


def main(argv):
    if len(argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    pvd, xmf = os.path.abspath(argv[1]), os.path.abspath(argv[2])
    try:
        expected_n = int(argv[3])
    except ValueError:
        print("check_paraview: point count '%s' is not an integer" % argv[3], file=sys.stderr)
        return 2
    names = [a for a in argv[4].split(",") if a]
    for path in (pvd, xmf):
        if not os.path.isfile(path):
            fail("no such file: " + path)

    import numpy as np
    from paraview import simple

    readers = [("PVDReader", simple.PVDReader(FileName=pvd)),
               ("XDMFReader", simple.XDMFReader(FileNames=[xmf]))]
    if hasattr(simple, "Xdmf3ReaderS"):
        readers.append(("Xdmf3ReaderS", simple.Xdmf3ReaderS(FileName=[xmf])))

    times = {name: as_list(r.TimestepValues) for name, r in readers}
    reference = times["PVDReader"]
    if not reference:
        fail("PVDReader reports no time steps in " + pvd)
    for name, t in times.items():
        if len(t) != len(reference) or any(
                abs(a - b) > 1e-12 * max(1.0, abs(b)) for a, b in zip(t, reference)):
            fail("%s times %s differ from the .pvd times %s" % (name, t, reference))

    components = {}
    for t in reference:
        shots = [(name, snapshot(name, r, t, expected_n, names)) for name, r in readers]
        base_name, (base_points, base_arrays) = shots[0]
        for name, (points, arrays) in shots[1:]:
            if points.shape != base_points.shape or not np.array_equal(points, base_points):
                fail("t=%r: positions from %s differ from %s" % (t, name, base_name))
            for a in names:
                x, y = base_arrays[a], arrays[a]
                if x.shape != y.shape or not np.array_equal(x.astype(np.float64),
                                                            y.astype(np.float64)):
                    fail("t=%r: array '%s' from %s differs from %s (shapes %s, %s)"
                         % (t, a, name, base_name, x.shape, y.shape))
        for a in names:
            components[a] = 1 if base_arrays[a].ndim == 1 else base_arrays[a].shape[1]

    print("check_paraview: OK: %s; %d time steps (%s .. %s); %d points; arrays %s; "
          "identical data from every reader"
          % (", ".join(name for name, _ in readers), len(reference), repr(reference[0]),
             repr(reference[-1]), expected_n,
             " ".join("%s(%d)" % (a, components.get(a, 0)) for a in names)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
