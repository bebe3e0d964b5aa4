"""Firmware images written as nesC-like component configurations (``...AppC``) and modules (``...C``/``...P``).

``blink``: TinyOS's Blink. ``wavefront``: the paper's Table I distributed wavefront (with Table II's Pull rule as an
option), hand-written: the reference and benchmark baseline for the rule-language version in ``rules/``.
"""
