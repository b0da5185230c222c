"""Every public function and class of the curated API has a numpydoc docstring.

Like python-control's ``docstrings_test.py``: functions taking arguments must document each of
them in a ``Parameters`` section (keyword ``self``/``cls`` excepted; dataclasses document fields
in ``Parameters`` or ``Attributes``).
"""

from __future__ import annotations

import inspect
import re

import pytest

import yawdamper


def _public():
    for name in yawdamper.__all__:
        obj = getattr(yawdamper, name)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            yield name, obj


@pytest.mark.parametrize("name,obj", list(_public()), ids=[n for n, _ in _public()])
def test_public_docstring(name, obj):
    doc = inspect.getdoc(obj)
    assert doc and len(doc.strip()) > 10, f"{name} has no docstring"
    if inspect.isclass(obj):
        return
    params = [p for p in inspect.signature(obj).parameters.values()
              if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    if not params:
        return
    assert re.search(r"^Parameters\n-+", doc, re.M), f"{name}: no Parameters section"
    section = doc.split("Parameters", 1)[1]
    for p in params:
        assert re.search(rf"^{p.name}\b|, {p.name}\b", section, re.M), f"{name}: parameter {p.name} undocumented"
