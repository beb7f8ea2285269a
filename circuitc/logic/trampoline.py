"""Recursion without Python's call stack: a recursive walk written as generators, run from a list.

A step of the walk is a generator that yields a request (the arguments of a sub-step) wherever it
would call itself, receives the sub-step's result back from the yield, and returns its own.
:func:`drive` runs such a walk with an explicit stack, so its depth is bounded by memory, not by
``sys.getrecursionlimit()`` (trees may nest 1000 deep, their netlists as deep).
"""

from __future__ import annotations

from typing import Any, Callable, Generator, TypeVar

Result = TypeVar("Result")


def drive(step: Callable[..., Generator[tuple, Any, Result]], *args) -> Result:
    """Run ``step(*args)``, each request ``r`` it (or a sub-step) yields answered by running ``step(*r)``;
    return the outermost step's result."""
    stack = [step(*args)]
    send: Any = None
    first = True
    while True:
        gen = stack[-1]
        try:
            request = next(gen) if first else gen.send(send)
        except StopIteration as stop:
            stack.pop()
            send, first = stop.value, False
            if not stack:
                return send
            continue
        stack.append(step(*request))
        first = True
