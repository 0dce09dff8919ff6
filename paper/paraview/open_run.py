"""Open the ParaView files of one run: the layer profiles (profiles.vtp, a polyline along z
with every profile quantity as point data) and the particle snapshots (snapshots.pvd, spheres
of their own radius coloured by the streamwise velocity, dark blue leftwards to yellow
rightwards as in Fig. 1 of the paper).

    pvpython paper/paraview/open_run.py build/runs/figdata/concave_phi550_g2e-06
    xvfb-run -a pvbatch3.11 paper/paraview/open_run.py RUN_DIR --screenshot run.png

The first opens a ParaView window; the second renders the last snapshot to a PNG without a
display (Debian 12: packages paraview, python3-paraview and xvfb; pvbatch3.11 is Debian's name
of pvbatch; python3-paraview conflicts with libvtk9-dev, the build's VTK, so use a machine
without the build dependencies).
RUN_DIR is a folder where `granular-analysis profiles` has written its output.
"""
import argparse
import os
import sys

from paraview import simple as pv


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run_dir")
    parser.add_argument("--screenshot", help="write a PNG of the last snapshot and exit")
    args = parser.parse_args(argv)

    profiles_file = os.path.join(args.run_dir, "profiles.vtp")
    snapshots_file = os.path.join(args.run_dir, "snapshots.pvd")
    for f in (profiles_file, snapshots_file):
        if not os.path.exists(f):
            sys.exit(f"open_run.py: {f}: missing (run granular-analysis profiles on the trajectory first)")

    view = pv.GetActiveViewOrCreate("RenderView")
    snapshots = pv.PVDReader(registrationName="snapshots", FileName=snapshots_file)
    spheres = pv.Glyph(registrationName="particles", Input=snapshots, GlyphType="Sphere")
    spheres.ScaleArray = ["POINTS", "radius"]
    spheres.ScaleFactor = 2.0  # the unit sphere glyph has diameter 1
    spheres.GlyphMode = "All Points"
    shown = pv.Show(spheres, view)
    pv.ColorBy(shown, ("POINTS", "velocity", "X"))
    lut = pv.GetColorTransferFunction("velocity")
    lut.ApplyPreset("Viridis (matplotlib)", True)
    lut.VectorMode = "Component"
    lut.VectorComponent = 0
    shown.SetScalarBarVisibility(view, True)

    profiles = pv.XMLPolyDataReader(registrationName="profiles", FileName=[profiles_file])
    line = pv.Show(profiles, view)
    line.LineWidth = 3.0
    pv.ColorBy(line, ("POINTS", "T"))

    animation = pv.GetAnimationScene()
    animation.UpdateAnimationUsingDataTimeSteps()
    animation.AnimationTime = snapshots.TimestepValues[-1] if snapshots.TimestepValues else 0.0
    view.CameraPosition = [0.0, -60.0, 10.0]
    view.CameraFocalPoint = [5.0, 5.0, 10.0]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    pv.ResetCamera(view)
    if args.screenshot:
        pv.SaveScreenshot(args.screenshot, view, ImageResolution=[1200, 900])
    else:
        pv.Render(view)
        pv.Interact(view)


if __name__ == "__main__":
    main(sys.argv[1:])
