#!/usr/bin/python3
"""Render a run's ParaView view (view.py, written by paraview_view.py) to a PNG without a
display: starts its own Xvfb on a free display, waiting until it accepts connections
(xvfb-run -a races when renders follow each other quickly: "bad X server connection"),
runs pvbatch with
DRYCOAT_SCREENSHOT set, stops the X server. Prints pvbatch's lines (one per object
loaded, with its points and cells).

Usage: render_view.py VIEW_PY OUT_PNG
"""
import os
import subprocess
import sys
import time


# ParaView's Python modules, unpacked by .ci/setup (python3-paraview conflicts with
# libvtk9-dev's python3-vtk9 in apt)
PARAVIEW_PYTHON = os.environ.get("DRYCOAT_PARAVIEW_PYTHON",
                                 "/opt/drycoat/python3-paraview/usr/lib/python3/dist-packages")


def render_once(view_py, png, timeout):
    """One pvbatch run under a fresh Xvfb: (exit code, output). Xvfb -displayfd picks a free
    display and writes its number only once it accepts connections."""
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", "1", "-screen", "0", "1280x1024x24", "-nolisten", "tcp"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        n = xvfb.stdout.readline().strip()
        if not n.isdigit():
            return 3, f"Xvfb did not start (exit {xvfb.poll()})"
        env = dict(os.environ, DISPLAY=f":{n}", DRYCOAT_SCREENSHOT=os.path.abspath(png))
        env["PYTHONPATH"] = os.pathsep.join([PARAVIEW_PYTHON] + [p for p in [env.get("PYTHONPATH")] if p])
        r = subprocess.run(["pvbatch", view_py], env=env, capture_output=True, text=True, errors="replace",
                           timeout=timeout, cwd=os.path.dirname(view_py))
        return r.returncode, r.stdout + r.stderr
    finally:
        xvfb.stdout.close()
        xvfb.terminate()
        try:
            xvfb.wait(timeout=10)
        except subprocess.TimeoutExpired:
            xvfb.kill()


def render(view_py, png, timeout=600):
    """Returns (exit code, pvbatch output). pvbatch killed by a signal while creating its
    window (seen in CI runs on a loaded machine, twice in a row once: SIGABRT in
    vtkXOpenGLRenderWindow::CreateAWindow; the same view rendered 3 of 3 times alone) is
    tried again under a new X server, up to three tries, and the output says so; a view that
    fails three times, or fails with an exit code, is a failure."""
    view_py = os.path.abspath(view_py)
    rc, out = render_once(view_py, png, timeout)
    notes = []
    for attempt in range(2, 4):        # seen twice in a row on a loaded CI machine: up to three tries
        if rc >= 0:
            break
        notes.append(f"render_view: pvbatch died by signal {-rc} on try {attempt - 1}; trying again under a new X "
                     f"server (that try's output, its head: {out[:300]!r})")
        time.sleep(2.0 * (attempt - 1))
        rc, out = render_once(view_py, png, timeout)
    return rc, "".join(n + "\n" for n in notes) + out


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    rc, out = render(*argv)
    sys.stdout.write("".join(ln + "\n" for ln in out.splitlines() if ln.startswith("view:")))
    if rc != 0 or not os.path.exists(argv[1]):
        print(f"render_view: pvbatch failed (exit {rc}):\n{out[-2000:]}", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
