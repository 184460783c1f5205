"""Peer renderer for `chimes bench render`: Mitsuba 3 (`scalar_spectral`, CPU) on the same heightfield.

The bench writes its terrain mesh (vertex positions and triangles as .npy) and calls this script, which
renders that mesh with a nadir perspective camera at the bench's height and field of view, a directional
sun plus a constant sky and a diffuse material, `--size`² pixels at `--spp` samples with `--threads`
threads, and prints one JSON line: camera samples, wall and CPU seconds of the render call, peak RSS and
the Mitsuba version. It computes nothing of the chimes model: it only measures the peer's speed on a
comparable scene. Needs `pip install mitsuba` (tested with 3.9.1); `chimes bench render --python` picks
the interpreter.
"""

import argparse
import json
import math
import resource
import sys
import time

import numpy as np


def triangle_mesh(mi, positions: np.ndarray, faces: np.ndarray):
    """A Mitsuba mesh from vertex positions [n, 3] and triangle vertex indices [m, 3]."""
    mesh = mi.Mesh("terrain", positions.shape[0], faces.shape[0], has_vertex_normals=False)
    params = mi.traverse(mesh)
    params["vertex_positions"] = np.ascontiguousarray(positions, dtype=np.float32).ravel()
    params["faces"] = np.ascontiguousarray(faces, dtype=np.uint32).ravel()
    params.update()
    return mesh


def peak_rss_mb() -> float:
    """Peak resident set of this process (Linux VmHWM, reset at exec, unlike ru_maxrss), MB; 0 elsewhere."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return float(line.split()[1]) / 1024.0
    except OSError:
        pass
    return 0.0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--positions", required=True, help="vertex positions, m, .npy float32 [n, 3]")
    ap.add_argument("--faces", required=True, help="triangle vertex indices, .npy uint32 [m, 3]")
    ap.add_argument("--size", type=int, default=512, help="image edge, pixels")
    ap.add_argument("--pixel-gsd", type=float, default=0.7, help="pixel footprint on the focus plane, m")
    ap.add_argument("--sensor-z", type=float, required=True, help="camera height in the mesh frame, m")
    ap.add_argument("--focus-z", type=float, required=True, help="focus plane height in the mesh frame, m")
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--threads", type=int, default=0, help="0 = all")
    ap.add_argument("--max-depth", type=int, default=5, help="Mitsuba max_depth (5 = 3 bounces after direct)")
    ap.add_argument("--rr-depth", type=int, default=2, help="Mitsuba rr_depth (Russian roulette from this depth)")
    ap.add_argument("--sun-zenith", type=float, default=37.5, help="deg")
    ap.add_argument("--sun-azimuth", type=float, default=199.88, help="deg clockwise from north (+y)")
    ap.add_argument("--sun-irradiance", type=float, default=1000.0, help="on a plane normal to the beam")
    ap.add_argument("--sky-radiance", type=float, default=30.0)
    ap.add_argument("--reflectance", type=float, default=0.3)
    args = ap.parse_args()

    import drjit as dr
    import mitsuba as mi

    mi.set_variant("scalar_spectral")
    if args.threads > 0:
        dr.set_thread_count(args.threads)
    faces = np.load(args.faces)
    mesh = triangle_mesh(mi, np.load(args.positions), faces)
    mesh.set_bsdf(mi.load_dict({"type": "diffuse", "reflectance": {"type": "spectrum", "value": args.reflectance}}))
    zt, az = math.radians(args.sun_zenith), math.radians(args.sun_azimuth)
    to_sun = [math.sin(zt) * math.sin(az), math.sin(zt) * math.cos(az), math.cos(zt)]
    half_width = 0.5 * args.size * args.pixel_gsd
    fov = 2.0 * math.degrees(math.atan(half_width / (args.sensor_z - args.focus_z)))
    scene = mi.load_dict(
        {
            "type": "scene",
            "integrator": {"type": "path", "max_depth": args.max_depth, "rr_depth": args.rr_depth},
            "sensor": {
                "type": "perspective",
                "fov": fov,
                "fov_axis": "x",
                "to_world": mi.ScalarTransform4f().look_at(
                    origin=[0.0, 0.0, args.sensor_z], target=[0.0, 0.0, args.focus_z], up=[0.0, 1.0, 0.0]
                ),
                "film": {
                    "type": "hdrfilm",
                    "width": args.size,
                    "height": args.size,
                    "rfilter": {"type": "box"},
                },
                "sampler": {"type": "independent", "sample_count": args.spp},
            },
            "sun": {
                "type": "directional",
                "direction": [-v for v in to_sun],
                "irradiance": {"type": "spectrum", "value": args.sun_irradiance},
            },
            "sky": {"type": "constant", "radiance": {"type": "spectrum", "value": args.sky_radiance}},
            "terrain": mesh,
        }
    )
    ru0 = resource.getrusage(resource.RUSAGE_SELF)
    t0 = time.perf_counter()
    img = np.array(mi.render(scene, spp=args.spp))
    wall = time.perf_counter() - t0
    ru1 = resource.getrusage(resource.RUSAGE_SELF)
    cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
    if not np.all(np.isfinite(img)):
        print("mitsuba driver: non-finite pixels", file=sys.stderr)
        return 1
    print(
        json.dumps(
            {
                "mitsuba": mi.__version__,
                "max_depth": args.max_depth,
                "rr_depth": args.rr_depth,
                "variant": mi.variant(),
                "triangles": int(faces.shape[0]),
                "threads": int(dr.thread_count()),
                "samples": args.size * args.size * args.spp,
                "wall_s": wall,
                "cpu_s": cpu,
                "peak_rss_mb": peak_rss_mb(),
                "mean_pixel": float(img.mean()),
            }
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
