"""The flight-controller boards flightmix knows: outputs and PWM timer groups.

PWM outputs run off hardware timers, and every output of one timer shares one rate. The
firmware writes the rate of each output in index order, so within a group the last output
written, the one with the highest index, sets the rate of the whole group (reference section 8).
Rates 0..490 Hz select standard PWM; 150000..1200000 select DShot.

>>> b = board("pixracer-pro")
>>> b.n_outputs, b.group_of(5)
(8, (4, 5))
>>> b.effective_rates([490.0] * 5 + [50.0] * 5)
(490.0, 490.0, 490.0, 490.0, 50.0, 50.0, 50.0, 50.0)
>>> rate_kind(600000.0), rate_kind(490.0), rate_kind(1000.0)
('dshot', 'pwm', 'invalid')
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

from flightmix.errors import BoardError as BoardError  # re-exported (old import path)

#: Highest standard PWM rate, Hz.
PWM_MAX_HZ = 490.0
#: DShot rates, Hz (DShot150 .. DShot1200).
DSHOT_MIN_HZ = 150_000.0
DSHOT_MAX_HZ = 1_200_000.0

RateKind = Literal["pwm", "dshot", "invalid"]


@dataclass(frozen=True)
class Board:
    """A flight-controller board: its name, number of PWM outputs and timer groups.

    Attributes
    ----------
    name
        The name used on the command line (``varmint``, ``pixracer-pro``).
    label
        A human-readable name.
    n_outputs
        Mixer outputs the board has (0 .. n_outputs - 1).
    timer_groups
        Outputs sharing one timer, hence one rate; every output is in exactly one group.
    """

    name: str
    label: str
    n_outputs: int
    timer_groups: tuple[tuple[int, ...], ...]

    def __post_init__(self) -> None:
        flat = sorted(i for g in self.timer_groups for i in g)
        if flat != list(range(self.n_outputs)):
            raise BoardError(
                f"{self.name}: timer groups must cover outputs 0..{self.n_outputs - 1}"
            )

    def has_output(self, output: int) -> bool:
        """Whether mixer output ``output`` exists on this board."""
        return 0 <= output < self.n_outputs

    def group_of(self, output: int) -> tuple[int, ...]:
        """The timer group holding ``output``."""
        for group in self.timer_groups:
            if output in group:
                return group
        raise BoardError(f"{self.name} has no output {output} (outputs 0..{self.n_outputs - 1})")

    @staticmethod
    def group_label(group: Sequence[int]) -> str:
        """``outputs 4-7`` for a group of consecutive outputs, else ``outputs 4, 6``."""
        g = sorted(group)
        if len(g) > 2 and g == list(range(g[0], g[-1] + 1)):
            return f"outputs {g[0]}-{g[-1]}"
        return "outputs " + ", ".join(str(i) for i in g)

    def rate_setter(self, output: int) -> int:
        """The output whose rate the group of ``output`` runs at (the highest index)."""
        return max(self.group_of(output))

    def effective_rates(self, rates: Sequence[float]) -> tuple[float, ...]:
        """The rate each of this board's outputs actually runs at, from the requested ``rates``
        of the mixer header (one per mixer output; entries beyond the board are ignored)."""
        return tuple(float(rates[self.rate_setter(i)]) for i in range(self.n_outputs))


def rate_kind(rate_hz: float) -> RateKind:
    """``"pwm"`` for 0..490 Hz, ``"dshot"`` for 150000..1200000 Hz, else ``"invalid"``."""
    if 0.0 <= rate_hz <= PWM_MAX_HZ:
        return "pwm"
    if DSHOT_MIN_HZ <= rate_hz <= DSHOT_MAX_HZ:
        return "dshot"
    return "invalid"


#: The boards, by name. The first is the default.
BOARDS: Mapping[str, Board] = {
    "varmint": Board("varmint", "Varmint 10X/11X", 10, ((0, 1, 2, 3), (4, 5, 6, 7), (8, 9))),
    "pixracer-pro": Board("pixracer-pro", "Pixracer Pro", 8, ((0, 1, 2, 3), (4, 5), (6, 7))),
}
DEFAULT_BOARD = "varmint"


def board(name: str | Board) -> Board:
    """The board called ``name`` (a key of :data:`BOARDS`); :class:`BoardError` if unknown."""
    if isinstance(name, Board):
        return name
    key = name.strip().lower().replace("_", "-")
    if key in BOARDS:
        return BOARDS[key]
    raise BoardError(f"unknown board {name!r}: expected one of {', '.join(BOARDS)}")
