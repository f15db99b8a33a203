"""The figure file formats, importable without Matplotlib (the CLI's ``--format`` choices)."""

#: file formats :func:`snakepath.viz.figures.save_paper_figures` and ``--format`` accept
FORMATS = ("png", "pdf", "svg")

__all__ = ["FORMATS"]
