"""Report layer: figures, output files, the HTML/Markdown report.

Import-light: Matplotlib loads with ``report.figures`` (which also registers the ch. 6 and 6-DOF
plot kinds), not with the package, so ``standoff mc`` and ``standoff verify`` start without it.
"""
