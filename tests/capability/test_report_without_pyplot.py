"""The report modules draw on matplotlib Figure objects: importing or using them selects no backend and
never imports pyplot (a Jupyter user's backend is left alone)."""
import subprocess
import sys
import textwrap


def test_report_modules_leave_the_backend_alone():
    code = textwrap.dedent("""
        import sys
        import matplotlib
        matplotlib.use("svg")                    # the user's choice
        import numpy as np
        import pandas as pd
        import shipid.report.capability as cap
        import shipid.report.compare, shipid.report.dp, shipid.report.figures as figs
        import shipid.report.manoeuvres, shipid.report.mooring
        from shipid.report.html import figure_to_png_bytes
        frame = pd.DataFrame({"case": "intact", "kind": "intact", "current": 0.0,
                              "direction_deg": np.arange(0.0, 360.0, 30.0), "max_wind": 20.0, "dp_number": 7})
        for fig in (cap.polar_figure(frame), cap.dp_number_figure(frame), cap.parity_figure([1, 2], [1, 2]),
                    figs.timeseries_figure(np.arange(3.0), {"X": np.ones(3)}, {"m": {"X": np.ones(3)}}, ["X"], "t")):
            assert figure_to_png_bytes(fig)[:4] == b"\\x89PNG"
        assert matplotlib.get_backend() == "svg", matplotlib.get_backend()
        assert "matplotlib.pyplot" not in sys.modules
        print("ok")
    """)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0 and res.stdout.strip() == "ok", res.stderr
