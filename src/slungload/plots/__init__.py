"""Figures. The only package that imports matplotlib, and only inside functions.

Every function takes ``ax=None`` or a figure-level argument, returns the
``Figure`` and never calls ``show()``.
"""
