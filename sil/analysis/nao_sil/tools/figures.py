"""Saving a figure, one way for every tool: atomically, at a fixed resolution, with matplotlib's
own fixed metadata (its version; a PNG of the Agg backend holds no date), so that the same data
give the same bytes and a reader never sees half a file."""

import os


def save(fig, path, dpi):
    """Write the matplotlib figure fig to path (PNG) through path.tmp.png, then close it;
    returns path."""
    import matplotlib.pyplot as plt
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=dpi)
    os.replace(tmp, path)
    plt.close(fig)
    return path
