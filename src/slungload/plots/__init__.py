"""Figures, the interactive report and animations, drawn from the arrays they are given.

matplotlib (and plotly, for :mod:`slungload.plots.report`) is imported inside the
functions. Nothing here imports a study or the command line; building a figure's
arrays from a study lives with the studies (:mod:`slungload.studies.figures`).

Every figure function returns a ``matplotlib.figure.Figure`` not attached to pyplot
and never calls ``show()``. Single-panel functions take ``ax=None`` (an Axes to draw
into; a new figure when None); multi-panel ones take ``fig=None`` (a ``Figure`` or
``SubFigure``). :func:`slungload.plots.flight.save_figure` writes PNG, PDF or SVG
atomically. :mod:`slungload.plots.style` gives every controller its one label and
colour, and the journal sizes (:func:`slungload.plots.style.figure_style`).
"""
