"""A sphinx-gallery image scraper for the figures snakepath returns.

snakepath's figure functions build a :class:`matplotlib.figure.Figure` without pyplot (no
global backend switch), so sphinx-gallery's own Matplotlib scraper, which walks pyplot's
figure manager, does not see them. This one saves the figure a gallery block ends with (the
value of the block's last expression, which sphinx-gallery keeps as ``___``).
"""

from matplotlib.figure import Figure
from sphinx_gallery.scrapers import figure_rst


def returned_figure(block, block_vars, gallery_conf, **kwargs):
    """Save the Figure a block's last expression returned and give its reST.

    Parameters
    ----------
    block : tuple
        The block (label, content, line number); unused.
    block_vars : dict
        The block's variables: ``example_globals`` and ``image_path_iterator``.
    gallery_conf : dict
        sphinx-gallery's configuration (``src_dir``).
    **kwargs
        Passed to :meth:`matplotlib.figure.Figure.savefig`.

    Returns
    -------
    str
        The reST of the image, empty when the block returned no figure.
    """
    namespace = block_vars["example_globals"]
    fig = namespace.get("___")
    if not isinstance(fig, Figure) or fig.canvas.manager is not None:
        return ""  # nothing returned, or a pyplot figure (sphinx-gallery's own scraper saves those)
    namespace["___"] = None  # a later block that returns nothing must not show it again
    path = next(block_vars["image_path_iterator"])
    fig.savefig(path, dpi=kwargs.get("dpi", 100))
    titles = fig._suptitle.get_text() if fig._suptitle is not None else ""
    return figure_rst([path], gallery_conf["src_dir"], titles)
