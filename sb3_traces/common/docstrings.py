"""Docstring helpers: the first sentence of a docstring (listings, ``--help``), and the parameter
list every algorithm's docstring ends with, written once for the parameters they share.

An algorithm's class docstring documents its own parameters as ``:param name: text`` (sb3-contrib's
style); :func:`complete_parameters` appends the entries it leaves out from the base class's table,
in the constructor's order, so ``help(CTrace)`` lists every parameter and the shared ones are
written once.
"""

from __future__ import annotations

import inspect
import re
from typing import Callable, Mapping

#: words ending in a full stop that do not end a sentence
_ABBREVIATIONS = ("e.g.", "i.e.", "cf.", "vs.", "al.", "Fig.", "Figs.", "Sec.", "eq.", "eqs.", "Eq.", "Eqs.", "No.", "approx.")
_PARAMETER = re.compile(r"^\s*:param\s+\*{0,2}(\w+):", re.MULTILINE)


def first_sentence(doc: str | None) -> str:
    """The first sentence of ``doc`` as plain text: its first paragraph joined onto one line, cut
    after the first full stop that ends a sentence (not one of an abbreviation such as "Fig." or
    "e.g.", nor a decimal point), reST's double back-quotes dropped. Empty for no docstring."""
    if not doc:
        return ""
    paragraph = inspect.cleandoc(doc).split("\n\n", 1)[0]
    text = " ".join(paragraph.split()).replace("``", "")
    for match in re.finditer(r"[.!?](?=\s|$)", text):
        end = match.end()
        word = text[:end].rsplit(" ", 1)[-1]
        if word in _ABBREVIATIONS:
            continue
        return text[:end]
    return text


def documented_parameters(doc: str | None) -> list[str]:
    """The names of the ``:param name:`` entries of ``doc``, in order."""
    return _PARAMETER.findall(doc or "")


def constructor_parameters(cls: type, base_init: Callable | None = None, ignored: tuple[str, ...] = ()) -> list[str]:
    """The keyword parameters of ``cls(...)``: those ``cls.__init__`` names, and where it passes
    ``**kwargs`` on to ``base_init``, that one's too (less ``ignored``). ``self`` and ``*args`` are
    not parameters; ``**kwargs`` is one only when there is no ``base_init`` to expand it into."""
    names: list[str] = []
    for parameter in list(inspect.signature(cls.__init__).parameters.values())[1:]:
        if parameter.kind is parameter.VAR_POSITIONAL:
            continue
        if parameter.kind is parameter.VAR_KEYWORD:
            if base_init is None or base_init is cls.__init__:
                names.append(parameter.name)
                continue
            names += [n for n in list(inspect.signature(base_init).parameters)[1:] if n not in names and n not in ignored]
            continue
        names.append(parameter.name)
    return names


def complete_parameters(doc: str | None, names: list[str], texts: Mapping[str, str]) -> str:
    """``doc`` with a ``:param name: text`` entry appended for every name of ``names`` it does not
    document yet, the text from ``texts`` (indented as ``doc``'s own entries)."""
    doc = inspect.cleandoc(doc or "")
    missing = [name for name in names if name not in documented_parameters(doc) and name in texts]
    if not missing:
        return doc
    entries = [f":param {name}: {texts[name]}" for name in missing]
    separator = "\n" if documented_parameters(doc) else "\n\n"
    return doc.rstrip() + separator + "\n".join(entries) + "\n"


def parameter_texts(doc: str | None) -> dict[str, str]:
    """``{name: text}`` of the ``:param name: text`` entries of ``doc`` (continuation lines joined
    with the line breaks and indentation they have in the cleaned docstring)."""
    texts: dict[str, str] = {}
    current = None
    for line in inspect.cleandoc(doc or "").splitlines():
        match = _PARAMETER.match(line)
        if match:
            current = match.group(1)
            texts[current] = line[match.end():].strip()
        elif current is not None and line.startswith((" ", "\t")) and line.strip():
            texts[current] += "\n    " + line.strip()
        else:
            current = None
    return texts
