"""Open one concave run in ParaView from Python, with the view of the ParaView GUI's state file:
the particles of the last snapshot coloured by v_x (dark blue-purple leftwards to yellow
rightwards, as in Fig. 1 of the paper) and, beside the cell, the layer profile u(z) coloured by
the granular temperature (paper/paraview/README.md).

    build/bin/granular-paraview state RUN_DIR        # writes RUN_DIR/view.pvsm
    pvpython paper/paraview/open_run.py RUN_DIR
    xvfb-run -a pvbatch3.11 paper/paraview/open_run.py RUN_DIR --screenshot run.png

The first opens a ParaView window; the second renders the view to a PNG without a display
(Debian 12: packages paraview, python3-paraview and xvfb; pvbatch3.11 is Debian's name of
pvbatch). python3-paraview conflicts with libvtk9-dev, the build's VTK, so these two commands run
on a machine without the build dependencies; beside the build, `paraview --state=RUN_DIR/view.pvsm`
opens the same view without Python.
RUN_DIR is a folder where `granular-analysis profiles` has written its output; a .pvsm file may
be given instead of RUN_DIR.
"""
import argparse
import os
import sys

from paraview import simple as pv


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run", help="run folder holding view.pvsm, or a state file (.pvsm)")
    parser.add_argument("--screenshot", help="write a PNG of the view and exit")
    args = parser.parse_args(argv)

    state = os.path.join(args.run, "view.pvsm") if os.path.isdir(args.run) else args.run
    if not os.path.exists(state):
        sys.exit(f"open_run.py: {state}: missing (write it with: build/bin/granular-paraview state {args.run})")

    pv.LoadState(state)
    view = pv.GetRenderViews()[0]
    pv.SetActiveView(view)
    if args.screenshot:
        # The size of the screenshot of the ParaView test (ctest/paraview/screenshot.cmake).
        pv.SaveScreenshot(args.screenshot, view, ImageResolution=[1000, 800])
    else:
        pv.Render(view)
        pv.Interact(view)


if __name__ == "__main__":
    main(sys.argv[1:])
