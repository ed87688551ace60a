"""The map's occupied cell centres, exported by hmcl-map-export (liboctomap/PCL, as the filter loads them)."""
import subprocess

import numpy as np


class MapError(Exception):
    pass


def parse_ply(data, source):
    """(N x 3 float32 cells, resolution) from hmcl-map-export's binary little-endian PLY."""
    end = data.find(b"end_header\n")
    if not data.startswith(b"ply\n") or end < 0:
        raise MapError(f"{source}: not a PLY file")
    header = data[:end].decode("ascii", "replace").splitlines()
    count, resolution = None, None
    for line in header:
        words = line.split()
        if words[:2] == ["element", "vertex"]:
            count = int(words[2])
        elif words[:2] == ["comment", "resolution"]:
            resolution = float(words[2])
    if "format binary_little_endian 1.0" not in header or count is None or resolution is None:
        raise MapError(f"{source}: expected hmcl-map-export's binary PLY with a resolution comment")
    body = data[end + len(b"end_header\n"):]
    if len(body) != count * 12:
        raise MapError(f"{source}: {len(body)} bytes of vertices, expected {count * 12}")
    return np.frombuffer(body, dtype="<f4").reshape(count, 3), resolution


def load(map_path, exporter):
    """Runs hmcl-map-export on `map_path` (.bt/.ot/.pcd/.ply)."""
    try:
        result = subprocess.run([exporter, "--map", map_path, "--out", "-"], capture_output=True, check=False)
    except OSError as e:
        raise MapError(f"{exporter}: {e} (build it: cmake --build build --target hmcl-map-export)") from e
    if result.returncode != 0:
        message = result.stderr.decode(errors="replace").strip().splitlines()
        raise MapError(message[-1] if message else f"{exporter} failed on {map_path}")
    return parse_ply(result.stdout, map_path)
