"""A module imported at its first use: the command line checks every input, and prints its
one-line errors, without first spending seconds importing matplotlib and scipy."""
from __future__ import annotations

import importlib


class LazyModule:
    def __init__(self, name: str):
        self._name = name

    def __getattr__(self, attr):
        return getattr(importlib.import_module(self._name), attr)
