"""What accuracy costs in time: every quality setting as a point of error against milliseconds.

    .venv/bin/python benchmarks/accuracy/run.py [--out report] [--studies lighting,blur,...] [--quick]

One module per study (lighting, blur, tessellation, shadows, cascades) and one runner (run.py:
the arguments, the list of studies, the Blender/GPU set-up, and the JSON, Markdown and plots
it writes). Every study module has the same interface:

    NAME = "blur"                   # its name for --studies; the runner writes OUT/<NAME>.json and OUT/<NAME>.md
    PLOT = "blur_accuracy.png"      # the plot's file name in OUT, or None for a study without one
    run(args, out) -> dict          # measure; returns the summary (JSON-serialisable) and writes nothing
    markdown(summary) -> str        # the study's section of the report
    plot(summary) -> np.ndarray     # (only if PLOT) the display-referred RGB canvas (plot.scatter)

Helpers shared by several studies are in common.py; the scatter plot in plot.py.
"""
