"""The controls in the page: a slider and a number field per numeric entry, a checkbox, a
dropdown or a text field otherwise (viser's GUI elements), built from :class:`Control`s.

A log-scaled entry's slider moves in log10 (its label says so) beside a number field that
holds the value itself; a linear entry's slider carries its own number field.  Every value
a person enters is checked (:func:`armctl.studio._controls.check_number`) before it reaches
the scenario: a refused value is put back and the reason shown.  Changes made by the
server (a reset, a value put back) do not count as edits: viser calls the callbacks of a
change the server made with ``event.client`` None.
"""

import math
import tomllib
from collections.abc import Callable
from typing import Any

from ._controls import Control, check_number

#: steps of a slider over its range
SLIDER_STEPS = 400


def _sig(x: float, digits: int = 6) -> float:
    """``x`` to ``digits`` significant digits (what the slider writes into the scenario)."""
    return float(f"{x:.{digits}g}")


def _marks(c: Control) -> tuple:
    lo, hi = c.lo or 0.0, c.hi or 1.0
    if c.log:
        marks = [(math.log10(lo), f"{lo:.3g}"), (math.log10(hi), f"{hi:.3g}")]
        if c.bound is not None:
            marks.insert(1, (math.log10(c.bound), f"bound {c.bound:.3g}"))
        return tuple(marks)
    marks = [(lo, f"{lo:.3g}"), (hi, f"{hi:.3g}")]
    if c.bound is not None:
        marks.insert(1, (c.bound, f"bound {c.bound:.3g}"))
    return tuple(marks)


class Entry:
    """The widgets of one control; ``on_change(control, value)`` gets every accepted edit,
    ``on_refused(control, message)`` every refused one."""

    def __init__(
        self,
        gui,
        c: Control,
        value: Any,
        on_change: Callable[[Control, Any], None],
        on_refused: Callable[[Control, str], None],
    ) -> None:
        self.c, self.gui = c, gui
        self.on_change, self.on_refused = on_change, on_refused
        self.value = value
        self.slider: Any = None
        self.number: Any = None
        self.widget: Any = None
        hint = (c.doc + (f" [{c.unit}]" if c.unit else "")).strip()
        if c.static:
            hint += " (slow: a new value compiles a new program)"
        if c.kind in ("number", "int"):
            self._numeric(gui, c, float(value), hint)
        elif c.kind == "bool":
            self.widget = gui.add_checkbox(c.label, bool(value), hint=hint)
            self.widget.on_update(self._from_widget)
        elif c.kind == "choice":
            options = tuple(c.choices) or (str(value),)
            self.widget = gui.add_dropdown(c.label, options, initial_value=str(value), hint=hint)
            self.widget.on_update(self._from_widget)
        else:
            self.widget = gui.add_text(c.label, _toml_value(value), hint=hint)
            self.widget.on_update(self._from_text)

    def _numeric(self, gui, c: Control, x: float, hint: str) -> None:
        lo, hi = float(c.lo), float(c.hi)  # type: ignore[arg-type]
        if c.log:
            a, b = math.log10(lo), math.log10(hi)
            self.slider = gui.add_slider(f"{c.label} (log10)", min=a, max=b,
                                         step=(b - a) / SLIDER_STEPS,
                                         initial_value=min(max(math.log10(x), a), b),
                                         marks=_marks(c), hint=hint)  # fmt: skip
            unit = f" [{c.unit}]" if c.unit else ""
            self.number = gui.add_number(f"{c.label}{unit}", x, hint=hint)
            self.number.on_update(self._from_number)
        else:
            step = 1.0 if c.kind == "int" else (hi - lo) / SLIDER_STEPS
            self.slider = gui.add_slider(c.label, min=lo, max=hi, step=step,
                                         initial_value=min(max(x, lo), hi), marks=_marks(c),
                                         hint=hint)  # fmt: skip
        self.slider.on_update(self._from_slider)

    # -- edits -----------------------------------------------------------------------

    def _accept(self, x: Any) -> None:
        self.value = x
        self.on_change(self.c, x)

    def _refuse(self, message: str) -> None:
        self.set(self.value)
        self.on_refused(self.c, message)

    def _from_slider(self, event) -> None:
        if event.client is None:
            return
        raw = float(self.slider.value)
        x = _sig(10.0**raw) if self.c.log else _sig(raw)
        if self.c.kind == "int":
            x = round(x)
        why = check_number(self.c, x)
        if why:
            self._refuse(why)
            return
        if self.number is not None:
            self.number.value = x
        self._accept(x)

    def _from_number(self, event) -> None:
        if event.client is None:
            return
        x = self.number.value
        why = check_number(self.c, x)
        if why:
            self._refuse(why)
            return
        x = float(x)
        self.slider.value = min(max(math.log10(x), self.slider.min), self.slider.max)
        self._accept(x)

    def _from_widget(self, event) -> None:
        if event.client is None:
            return
        v = self.widget.value
        self._accept(bool(v) if self.c.kind == "bool" else str(v))

    def _from_text(self, event) -> None:
        if event.client is None:
            return
        text = self.widget.value
        try:
            v = tomllib.loads(f"v = {text}")["v"]
        except (tomllib.TOMLDecodeError, ValueError, RecursionError):
            self._refuse(f"{self.c.label}: cannot read '{text}' as a value (lists as [1, 2])")
            return
        flat = v if isinstance(v, list) else [v]
        flat = [x for row in flat for x in (row if isinstance(row, list) else [row])]
        bad = [x for x in flat if not isinstance(x, int | float) or not math.isfinite(x)]
        if bad or not flat:
            self._refuse(f"{self.c.label}: '{text}' must hold finite numbers")
            return
        self._accept(v)

    # -- from the server ---------------------------------------------------------------

    def set(self, value: Any) -> None:
        """Show ``value`` (a reset, or a refused value put back); no edit is reported."""
        self.value = value
        if self.slider is not None:
            x = float(value)
            s = math.log10(x) if self.c.log and x > 0 else x
            self.slider.value = min(max(s, self.slider.min), self.slider.max)
            if self.number is not None:
                self.number.value = x
        elif self.widget is not None:
            self.widget.value = _toml_value(value) if self.c.kind == "text" else value

    def remove(self) -> None:
        for h in (self.slider, self.number, self.widget):
            if h is not None:
                h.remove()


def _toml_value(v: Any) -> str:
    from ._document import _value

    return _value(v)
