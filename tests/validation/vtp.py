"""Reader for the VTK PolyData frames unisph writes (.vtp, appended raw binary, optional zlib)
and their .pvd collection. Only numpy; mirrors src/io/vtk_writer.cpp."""
import re
import struct
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import numpy as np

_TYPES = {"Float32": "<f4", "Float64": "<f8", "Int32": "<i4", "Int64": "<i8",
          "UInt8": "<u1", "UInt32": "<u4", "UInt64": "<u8", "Int8": "<i1"}


def read_pvd(path):
    """[(time, Path of the .vtp)] of a .pvd collection, in time order."""
    path = Path(path)
    root = ET.parse(path).getroot()
    out = [(float(d.get("timestep")), path.parent / d.get("file")) for d in root.iter("DataSet")]
    return sorted(out, key=lambda e: e[0])


def read_vtp(path):
    """dict with 'time', 'points' (n x 3) and every PointData array (n or n x k)."""
    data = Path(path).read_bytes()
    start = data.index(b"<AppendedData")
    underscore = data.index(b"_", data.index(b">", start)) + 1
    header = data[:start].decode()
    m = re.search(r'header_type="(\w+)"', header)
    hdr = "<Q" if (m is None or m.group(1) == "UInt64") else "<I"
    hsize = struct.calcsize(hdr)
    compressed = "compressor=" in header
    out = {}
    t = re.search(r'Name="TimeValue"[^>]*>([^<]+)<', header)
    out["time"] = float(t.group(1)) if t else float("nan")
    npts = int(re.search(r'NumberOfPoints="(\d+)"', header).group(1))
    for tag in re.finditer(r"<DataArray ([^>]*)/>", header):
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', tag.group(1)))
        if attrs.get("format") != "appended":
            continue
        off = underscore + int(attrs["offset"])
        dtype = np.dtype(_TYPES[attrs["type"]])
        if compressed:
            nblocks, bsize, last = struct.unpack_from(hdr * 3, data, off)
            sizes = struct.unpack_from(hdr * nblocks, data, off + 3 * hsize)
            pos = off + (3 + nblocks) * hsize
            raw = b""
            for s in sizes:
                raw += zlib.decompress(data[pos:pos + s])
                pos += s
        else:
            (nbytes,) = struct.unpack_from(hdr, data, off)
            raw = data[off + hsize: off + hsize + nbytes]
        arr = np.frombuffer(raw, dtype=dtype).copy()
        ncomp = int(attrs.get("NumberOfComponents", "1"))
        if ncomp > 1:
            arr = arr.reshape(-1, ncomp)
        name = attrs["Name"]
        out["points" if name == "Points" else name] = arr
    assert out["points"].shape[0] == npts, f"{path}: {out['points'].shape[0]} points, header says {npts}"
    return out
