"""Target analysis (paper 5.2): what each handle's target trajectory asks of the mechanism.

Per handle: the period by FFT, PCA (point / line / planar / space curve and world plane),
primitive fits (line, circle or arc, ellipse, helix) with RMS orthogonal residuals, the Table 1
motion category and candidate part types; then the driving axes. numpy and scipy only.

    from cadtoy.analysis import analyze
    from cadtoy.analysis.report import format_table
    result = analyze({"head": trajectory}, toy.box)   # trajectory: (N, 3) mm
    print(format_table(result))
"""

from cadtoy.analysis.analyze import Analysis, HandleAnalysis, HandleProbe, analyze, analyze_handle
from cadtoy.analysis.axes import DrivingAxis
from cadtoy.analysis.classify import CANDIDATES
from cadtoy.analysis.tolerance import Tolerance
from cadtoy.analysis.toy import analyze_toy

__all__ = [
    "CANDIDATES",
    "Analysis",
    "DrivingAxis",
    "HandleAnalysis",
    "HandleProbe",
    "Tolerance",
    "analyze",
    "analyze_handle",
    "analyze_toy",
]
