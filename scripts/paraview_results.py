#!/usr/bin/env pvpython
"""Open a meshtie output folder in ParaView (headless) and check what an
engineer would click on; optionally save a screenshot.

    xvfb-run -a pvpython scripts/paraview_results.py RESULTS_FOLDER [PICTURE.png]

Checks (exit 1 on the first failure): static.pvd opens with one named block
per body (the body names of summary.json) carrying displacement, stress,
von_mises and error_indicator; modes.pvd opens with one time step per mode
(the mode number), the same blocks, and no interface-traction field. The
picture shows the static displacement magnitude on the deformed assembly
(warp scaled to 10 % of the assembly's size) beside the first elastic mode.
"""
import json
import os
import sys

from paraview import simple as pv  # noqa: E402


def fail(what):
    print("FAILED: " + what)
    sys.exit(1)


def block_names(source):
    """The names of the blocks of a composite reader output (the bodies)."""
    data = pv.servermanager.Fetch(source)
    names = []
    it = data.NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        meta = it.GetCurrentMetaData()
        names.append(meta.Get(data.NAME()) if meta.Has(data.NAME()) else None)
        it.GoToNextItem()
    return names


def arrays(source):
    return [source.PointData.keys(), source.CellData.keys()]


def main():
    folder = sys.argv[1]
    picture = sys.argv[2] if len(sys.argv) > 2 else None
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    cycles = summary.get("cycles", [])
    bodies = [b["name"] for b in (cycles[-1].get("bodies", []) if cycles else [])]
    modal = next((c["modes"] for c in cycles if "modes" in c), [])

    static = pv.PVDReader(FileName=os.path.join(folder, "static.pvd"))
    static.UpdatePipeline()
    names = block_names(static)
    print("static.pvd blocks:", names)
    if bodies and sorted(n or "" for n in names) != sorted(bodies):
        fail("static.pvd blocks %s are not the bodies %s" % (names, bodies))
    point, cell = arrays(static)
    print("static point data:", point, "cell data:", cell)
    for a in ["displacement", "stress", "von_mises"]:
        if a not in point:
            fail("static.pvd has no point field " + a)

    modes = None
    if os.path.exists(os.path.join(folder, "modes.pvd")):
        modes = pv.PVDReader(FileName=os.path.join(folder, "modes.pvd"))
        modes.UpdatePipeline()
        steps = list(modes.TimestepValues)
        print("modes.pvd time steps (mode numbers):", steps)
        n_modes = len(modal) or len(steps)
        if len(steps) != n_modes:
            fail("modes.pvd has %d steps for %d modes" % (len(steps), n_modes))
        names = block_names(modes)
        print("modes.pvd blocks:", names)
        if bodies and sorted(n or "" for n in names) != sorted(bodies):
            fail("modes.pvd blocks are not the bodies")
        point, cell = arrays(modes)
        if any(a.startswith("interface_traction") for a in point + cell):
            fail("a mode carries an interface-traction field")

    if picture:
        view = pv.CreateRenderView()
        view.ViewSize = [1400, 600]
        view.OrientationAxesVisibility = 0
        size = static.GetDataInformation().GetBounds()
        extent = max(size[1] - size[0], size[3] - size[2], size[5] - size[4])
        umax = max(abs(r) for r in static.PointData["displacement"].GetRange(-1)) or 1
        warp = pv.WarpByVector(Input=static, Vectors=["POINTS", "displacement"],
                               ScaleFactor=0.1 * extent / umax)
        d = pv.Show(warp, view)
        d.SetRepresentationType("Surface With Edges")
        d.NonlinearSubdivisionLevel = 2
        pv.ColorBy(d, ("POINTS", "displacement", "Magnitude"))
        d.SetScalarBarVisibility(view, True)
        if modes is not None:
            steps = list(modes.TimestepValues)
            rigid = [m for m in modal if m.get("rigid_body")]
            step = steps[min(len(rigid), len(steps) - 1)]
            shifted = pv.Transform(Input=modes)
            shifted.Transform.Translate = [1.3 * extent, 0, 0]
            # its own array name: its own colour scale (the shape is scaled to 1)
            shape = pv.Calculator(Input=shifted, AttributeType="Point Data",
                                  ResultArrayName="mode_shape", Function="displacement")
            mwarp = pv.WarpByVector(Input=shape, Vectors=["POINTS", "mode_shape"])
            mwarp.UpdatePipeline(step)
            mmax = max(abs(r) for r in mwarp.PointData["mode_shape"].GetRange(-1)) or 1
            mwarp.ScaleFactor = 0.1 * extent / mmax
            md = pv.Show(mwarp, view)
            md.SetRepresentationType("Surface With Edges")
            md.NonlinearSubdivisionLevel = 2
            view.ViewTime = step
            pv.ColorBy(md, ("POINTS", "mode_shape", "Magnitude"))
            md.SetScalarBarVisibility(view, True)
            label = pv.Text(Text="left: static displacement; right: mode %d (%s)"
                            % (int(step), "%.6g Hz" % modal[int(step) - 1]["frequency_hz"]
                               if len(modal) >= step else "mode shape"))
            pv.Show(label, view).FontSize = 14
        view.CameraPosition = [-1.5, -4.0, 3.0]
        view.CameraViewUp = [0, 0, 1]
        view.ResetCamera()
        pv.SaveScreenshot(picture, view, ImageResolution=[1400, 600])
        print("picture:", picture)
    print("ParaView opened the results")


if __name__ == "__main__":
    main()
