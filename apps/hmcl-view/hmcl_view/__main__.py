"""hmcl-view: watch hmcl's LCM traffic (live or from a log) in Rerun — map, particles, estimate,
trails, scans, depth clouds, LOCALIZATION_STATUS and errors against ground truth.

  hmcl-view --map MAP [--lcm-url URL]          live
  hmcl-view --log RUN.lcmlog --map MAP         from a recording
  ... --save FILE.rrd                          write a recording (opens with `rerun FILE.rrd`, no hmcl needed)

With a display it opens the native viewer window; without one (a headless robot) it serves the web
viewer, to be opened from a laptop's browser. --web / --window choose explicitly.
"""
import argparse
import os
import signal
import socket
import sys
import time

import lcm
import rerun as rr

from . import mapcells, robot as robot_config, scene

HERE = os.path.dirname(os.path.abspath(__file__))


def data_dir():
    """hmcl's data folder (holding config/), found as the C++ apps find it (hmcl/core/data_paths.hpp):
    $HMCL_DATA_DIR, else relative to this package: PREFIX/share/hmcl when installed (the package is
    PREFIX/share/hmcl/python/hmcl_view), the checkout's root in a source tree (apps/hmcl-view/hmcl_view)."""
    if os.environ.get("HMCL_DATA_DIR"):
        return os.environ["HMCL_DATA_DIR"]
    installed = os.path.abspath(os.path.join(HERE, "..", ".."))
    if os.path.isdir(os.path.join(installed, "config")):
        return installed
    return os.path.abspath(os.path.join(HERE, "..", "..", ".."))



def parse_args(argv):
    p = argparse.ArgumentParser(prog="hmcl-view", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--map", required=True, help="map: OctoMap .bt/.ot or point cloud .pcd/.ply")
    p.add_argument("--config", default=os.path.join(data_dir(), "config/localization/nao_laser.yaml"),
                   help="hmcl-localize config (robot, channels, beam range, sigma_hit) (default: %(default)s)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one key of --config, as the other apps (repeatable), e.g. channels.scan=SCAN2")
    p.add_argument("--log", help="read this LCM log instead of live traffic")
    p.add_argument("--until", type=float, metavar="S", help="stop reading the log S seconds after its first event")
    p.add_argument("--lcm-url", default=None, help="LCM URL for live mode (default: $LCM_DEFAULT_URL or LCM's default)")
    p.add_argument("--save", metavar="FILE.rrd", help="also write the recording to this .rrd file")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--web", action="store_true", help="serve the web viewer (default without a display)")
    mode.add_argument("--window", action="store_true", help="open the native viewer window (default with a display)")
    p.add_argument("--web-port", type=int, default=9090, help="HTTP port of the web viewer (default: %(default)s)")
    p.add_argument("--grpc-port", type=int, default=9876, help="port the viewer streams data from (default: %(default)s)")
    p.add_argument("--bind", default="0.0.0.0", help="address the data server listens on (default: %(default)s)")
    p.add_argument("--memory-limit", default="2GiB", help="data the server keeps for late viewers (default: %(default)s)")
    p.add_argument("--laser-pose", help="laser in torso x,y,z,roll,pitch,yaw (m, rad), instead of the URDF chain")
    p.add_argument("--depth-pose", help="depth camera in torso x,y,z,roll,pitch,yaw, instead of the URDF chain")
    p.add_argument("--depth-max-points", type=int, default=1500, help="points shown per depth cloud (default: %(default)s)")
    p.add_argument("--fit-sigma", type=float, default=None,
                   help="scan fit colour scale [m]: red at 3 sigma (default: raycast.sigma_hit or 0.05)")
    p.add_argument("--map-export", default=None, help="hmcl-map-export executable (set by the build's launcher)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = p.parse_args(argv)
    if not args.save and not args.web and not args.window:
        if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
            args.window = True
        else:
            args.web = True
    return args


def number(config, key, value):
    """A config value that must be a number; the error names the key and where it came from."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    node = config.get("_set") or {}
    for part in key.split("."):
        node = node.get(part) if isinstance(node, dict) else None
    origin = "--set" if node is not None else config["_path"]
    raise robot_config.ConfigError(f"{origin}: key '{key}': expected a number, got '{value}'")


def not_an_lcm_log(path):
    """Why `path` is no LCM log (None when it starts like one): empty, no sync word, too short."""
    with open(path, "rb") as f:
        head = f.read(28)  # one event header: sync word, event number, timestamp, two lengths
    if not head:
        return "the file is empty (0 bytes), not an LCM log"
    if head[:4] != b"\xed\xa1\xda\x01":
        return "not an LCM log: it does not start with LCM's sync word 0xEDA1DA01; give a log written by lcm-logger or an hmcl app"
    if len(head) < 28:
        return f"{len(head)} bytes: too short for one LCM log event (a header alone is 28 bytes); the log is truncated"
    return None


def progress(args, text):
    if not args.quiet:
        print(text, file=sys.stderr, flush=True)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    start = time.monotonic()
    try:
        overrides = robot_config.parse_overrides(args.set)
        robot = robot_config.Robot(args.config, overrides)
        config = robot_config.load_config(args.config, overrides)
        beams = config.get("beams") or {}
        args.scan_range = (number(config, "beams.min_range", beams.get("min_range", 0.0)),
                           number(config, "beams.max_range", beams.get("max_range", 1e9)))
        if args.fit_sigma is None:
            args.fit_sigma = number(config, "raycast.sigma_hit", (config.get("raycast") or {}).get("sigma_hit", 0.05))
        args.sensor_pose = {}
        if args.laser_pose:
            args.sensor_pose["laser"] = robot_config.parse_pose6(args.laser_pose)
        if args.depth_pose:
            args.sensor_pose["depth"] = robot_config.parse_pose6(args.depth_pose)
        exporter = args.map_export or "hmcl-map-export"  # the launchers always pass theirs
        cells, resolution = mapcells.load(args.map, exporter)
    except robot_config.UsageError as e:
        print(f"hmcl-view: {e}", file=sys.stderr)
        return 2
    except (robot_config.ConfigError, mapcells.MapError) as e:
        print(f"hmcl-view: {e}", file=sys.stderr)
        return 1
    if args.log and not os.path.isfile(args.log):
        print(f"hmcl-view: --log {args.log}: no such file", file=sys.stderr)
        return 1
    if args.log:
        problem = not_an_lcm_log(args.log)
        if problem:  # as hmcl's C++ apps (hmcl/core/log_sniff.hpp): exit code 3, an unusable input
            print(f"hmcl-view: --log {args.log}: {problem}", file=sys.stderr)
            return 3
    if args.save:  # as every hmcl app: an output that is an input is refused (exit code 4)
        for flag, given in (("--log", args.log), ("--map", args.map), ("--config", args.config)):
            if given and os.path.exists(args.save) and os.path.exists(given) and os.path.samefile(args.save, given):
                print(f"hmcl-view: --save {args.save} is the same file as the input {flag} {given}; nothing written",
                      file=sys.stderr)
                return 4

    rr.init("hmcl-view")  # a fresh recording id per run, so two runs never merge in one viewer
    sinks = []
    if args.save:
        sinks.append(rr.FileSink(args.save))
    if args.window:
        # The venv's viewer: the launcher runs the venv's Python without putting its bin/ on PATH.
        venv_rerun = os.path.join(os.path.dirname(sys.executable), "rerun")
        rr.spawn(port=args.grpc_port, connect=False, memory_limit=args.memory_limit,
                 executable_path=venv_rerun if os.access(venv_rerun, os.X_OK) else None)
        sinks.append(rr.GrpcSink(f"rerun+http://127.0.0.1:{args.grpc_port}/proxy"))
    if args.web:
        sinks.append(rr.GrpcServerSink(bind_ip=args.bind, port=args.grpc_port, server_memory_limit=args.memory_limit,
                                       cors_allow_origin=["*"]))
    rr.set_sinks(*sinks, default_blueprint=scene.blueprint(cells))
    rr.send_recording_name(os.path.basename(args.log) if args.log else f"live {args.lcm_url or 'LCM default URL'}")
    if args.web:
        rr.serve_web_viewer(web_port=args.web_port, open_browser=False,
                            connect_to=f"rerun+http://127.0.0.1:{args.grpc_port}/proxy")
        host = socket.gethostname()
        print(f"hmcl-view: web viewer on http://{host}:{args.web_port}/?url=rerun%2Bhttp://{host}:{args.grpc_port}/proxy"
              f" (or http://localhost:{args.web_port}/?url=rerun%2Bhttp://localhost:{args.grpc_port}/proxy through"
              f" `ssh -L {args.web_port}:localhost:{args.web_port} -L {args.grpc_port}:localhost:{args.grpc_port}`;"
              f" native viewer: rerun rerun+http://{host}:{args.grpc_port}/proxy)", flush=True)

    view = scene.Scene(robot, cells, resolution, args)
    view.log_static()
    startup = time.monotonic() - start
    progress(args, f"hmcl-view: map {len(cells)} occupied cells at {resolution} m; ready after {startup:.2f} s")

    stop = {"now": False}
    signal.signal(signal.SIGINT, lambda *_: stop.update(now=True))
    signal.signal(signal.SIGTERM, lambda *_: stop.update(now=True))
    if args.log:
        read_log(args, view, stop)
    else:
        listen(args, view, stop)
    view.finish()
    counts = ", ".join(f"{k} {v}" for k, v in sorted(view.counts.items()))
    print(f"hmcl-view: {counts or 'no messages'}; {time.monotonic() - start:.1f} s", file=sys.stderr, flush=True)
    if args.log and (args.web or args.window) and not stop["now"]:
        print("hmcl-view: log shown; serving until Ctrl-C", flush=True)
        while not stop["now"]:
            time.sleep(0.2)
    rr.disconnect()  # flushes the .rrd file
    return 0


def read_log(args, view, stop):
    try:
        log = lcm.EventLog(args.log, "r")
    except (IOError, OSError) as e:
        print(f"hmcl-view: --log {args.log}: {e}", file=sys.stderr)
        return
    size = max(os.path.getsize(args.log), 1)
    next_report = 0.1
    first = None
    for event in log:
        if stop["now"]:
            break
        first = event.timestamp if first is None else first
        if args.until is not None and event.timestamp - first > args.until * 1e6:
            break
        view.handle(event.channel, event.data)
        done = log.tell() / size
        if done >= next_report:
            progress(args, f"hmcl-view {args.log}: {int(done * 100)}%")
            next_report += 0.1


def listen(args, view, stop):
    url = args.lcm_url or os.environ.get("LCM_DEFAULT_URL")
    try:
        bus = lcm.LCM(url) if url else lcm.LCM()
    except RuntimeError as e:
        print(f"hmcl-view: --lcm-url {url}: {e}", file=sys.stderr)
        return
    bus.subscribe(".*", lambda channel, data: view.handle(channel, data))
    progress(args, f"hmcl-view: listening on {url or 'LCM default URL'}; Ctrl-C stops")
    while not stop["now"]:
        try:
            bus.handle_timeout(200)
        except OSError:  # the provider ended, e.g. a file:// URL at the end of its log
            progress(args, f"hmcl-view: {url}: no more messages")
            break


if __name__ == "__main__":
    sys.exit(main())
