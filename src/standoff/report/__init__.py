"""Report layer: figures, output files, the HTML/Markdown report."""
