"""Render a field of meshtie's VTU output to PNG, headless (ParaView's pvbatch).

    xvfb-run -a pvbatch scripts/render_fields.py OUTPUT_DIR FIELD OUT.png \
        [--view x|y|z|iso] [--warp SCALE] [--clip-normal nx,ny,nz] [--prefix mode --index 7]

Loads every PREFIX-*_INDEX.vtu (or .pvtu) of OUTPUT_DIR (one per body), colours them by FIELD
on one shared colour scale, optionally warps by the displacement and clips, and
writes OUT.png.
"""
import argparse
import glob
import os

from paraview.simple import (Clip, ColorBy, GetActiveViewOrCreate, GetColorTransferFunction,
                             GetScalarBar, Hide, Render, ResetCamera, SaveScreenshot, Show,
                             WarpByVector, XMLPartitionedUnstructuredGridReader)

ap = argparse.ArgumentParser()
ap.add_argument("directory")
ap.add_argument("field")
ap.add_argument("png")
ap.add_argument("--view", default="iso")
ap.add_argument("--warp", type=float, default=0.0)
ap.add_argument("--clip-normal", default="")
ap.add_argument("--prefix", default="static", help="file prefix: static or mode")
ap.add_argument("--index", type=int, default=0, help="cycle or mode number of the files")
a = ap.parse_args()

view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [1200, 700]
view.Background = [1, 1, 1]
try:
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass
try:
    view.OrientationAxesVisibility = 1
except AttributeError:
    pass
ranges = []
shown = []
for f in sorted(glob.glob(os.path.join(a.directory, f"{a.prefix}-*_{a.index:02d}.vtu")) +
               glob.glob(os.path.join(a.directory, f"{a.prefix}-*_{a.index:02d}.pvtu"))):
    src = (XMLPartitionedUnstructuredGridReader(FileName=[f]) if f.endswith(".pvtu") else
           XMLUnstructuredGridReader(FileName=[f]))
    src.UpdatePipeline()
    if a.warp > 0:
        src = WarpByVector(Input=src, Vectors=["POINTS", "displacement"], ScaleFactor=a.warp)
    if a.clip_normal:
        src = Clip(Input=src, ClipType="Plane")
        src.ClipType.Normal = [float(v) for v in a.clip_normal.split(",")]
        src.ClipType.Origin = [0, 0, 0]
        src.Invert = 1
    src.UpdatePipeline()
    disp = Show(src, view)
    try:
        disp.NonlinearSubdivisionLevel = 3
    except AttributeError:
        pass
    disp.SetRepresentationType("Surface With Edges")
    disp.EdgeColor = [0.2, 0.2, 0.2]
    ColorBy(disp, ("POINTS", a.field))
    ranges.append(src.PointData[a.field].GetRange())
    shown.append(disp)
lut = GetColorTransferFunction(a.field)
lut.ApplyPreset("Jet", True)
lut.RescaleTransferFunction(min(r[0] for r in ranges), max(r[1] for r in ranges))
for d in shown:
    d.SetScalarBarVisibility(view, True)
bar = GetScalarBar(lut, view)
bar.Title = a.field
bar.ComponentTitle = ""
bar.TitleColor = [0, 0, 0]
bar.LabelColor = [0, 0, 0]
cam = view.GetActiveCamera()
directions = {"x": (1, 0, 0), "y": (0, -1, 0), "z": (0, 0, 1), "iso": (1, -1.4, 0.9)}
d = directions[a.view]
ResetCamera()
fp = cam.GetFocalPoint()
cam.SetPosition(fp[0] + 10 * d[0], fp[1] + 10 * d[1], fp[2] + 10 * d[2])
cam.SetViewUp(0, 0, 1) if a.view != "z" else cam.SetViewUp(0, 1, 0)
ResetCamera()
Render()
SaveScreenshot(a.png, view, ImageResolution=[1200, 700])
