"""Teleoperation input devices, each a small adapter that yields raw TCP twists.

``SpaceMouseInput`` (a 3Dconnexion SpaceMouse, ``pip install 'semsafe[spacemouse]'``) and
``GamepadInput`` (a gamepad, ``pip install 'semsafe[gamepad]'``) read their device in a
background thread and offer ``twist()``: the latest axes, with a dead zone, scaled to
``v_max`` [m/s] and ``w_max`` [rad/s], as a raw twist (6,) for ``TwistShaper.shape``. The
device is injectable (tests pass a fake one); by default the adapter opens the real one.
Axes follow the robot's base frame: x forward, y left, z up.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable

import numpy as np

from semsafe.exceptions import SemsafeError

DEAD_ZONE = 0.08
"""Axis values below this fraction of full scale count as zero (a device at rest drifts)."""


def _dead_zone(axes: np.ndarray) -> np.ndarray:
    """Axes in [-1, 1] with |a| < DEAD_ZONE zeroed and the rest rescaled to start at 0."""
    a = np.clip(axes, -1.0, 1.0)
    return np.where(np.abs(a) < DEAD_ZONE, 0.0, np.sign(a) * (np.abs(a) - DEAD_ZONE) / (1.0 - DEAD_ZONE))


class _DeviceThread:
    """Runs ``poll`` in a daemon thread until ``close``; ``poll`` updates the axes."""

    def __init__(self, v_max: float, w_max: float) -> None:
        self.scale = np.array([v_max] * 3 + [w_max] * 3)
        self._axes = np.zeros(6)
        self._lock = threading.Lock()
        self._running = True
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while self._running:
            try:
                self.poll()
            except Exception:  # a device unplugged mid-run: stop reading, the twist goes to zero
                with self._lock:
                    self._axes = np.zeros(6)
                return

    def poll(self) -> None:  # pragma: no cover - overridden
        raise NotImplementedError

    def _set(self, axes: np.ndarray) -> None:
        with self._lock:
            self._axes = _dead_zone(np.asarray(axes, float))

    def twist(self) -> np.ndarray:
        """The raw twist (6,) [m/s, rad/s] the device asks for now."""
        with self._lock:
            return self._axes * self.scale

    def close(self) -> None:
        self._running = False


class SpaceMouseInput(_DeviceThread):
    """A SpaceMouse: its six axes (x, y, z, roll, pitch, yaw in [-1, 1]) are the twist.

    Args:
        device: An open device with ``read()`` returning a state with those attributes
            (default: ``pyspacemouse.open()`` in the Z-up convention).
    """

    def __init__(self, device=None, v_max: float = 0.25, w_max: float = 0.8) -> None:
        if device is None:
            try:
                import pyspacemouse
            except ImportError as exc:
                raise SemsafeError(
                    "the SpaceMouse needs pyspacemouse: pip install 'semsafe[spacemouse]'"
                ) from exc
            try:
                device = pyspacemouse.open(axis_convention=pyspacemouse.AxisConvention.HID_Z_UP)
            except (RuntimeError, ValueError, OSError) as exc:
                raise SemsafeError(f"no SpaceMouse found: {exc}") from exc
        self.device = device
        super().__init__(v_max, w_max)

    def poll(self) -> None:
        s = self.device.read()
        self._set([s.x, s.y, s.z, s.roll, s.pitch, s.yaw])


GAMEPAD_AXES = {"ABS_Y": (0, -1), "ABS_X": (1, -1), "ABS_RY": (2, -1), "ABS_RX": (5, -1)}
"""Gamepad axis -> (twist index, sign): left stick forward/left moves x/y, right stick up moves
z, right stick sideways yaws."""
GAMEPAD_FULL_SCALE = 32768.0


class GamepadInput(_DeviceThread):
    """A gamepad: the sticks move the TCP (``GAMEPAD_AXES``).

    Args:
        read_events: Returns the next batch of events, each with ``code`` and ``state``
            (default: ``inputs.get_gamepad``, which blocks until the pad reports).
    """

    def __init__(
        self, read_events: Callable[[], Iterable] | None = None, v_max: float = 0.25, w_max: float = 0.8
    ) -> None:
        if read_events is None:
            try:
                import inputs
            except ImportError as exc:
                raise SemsafeError("the gamepad needs inputs: pip install 'semsafe[gamepad]'") from exc
            if not inputs.devices.gamepads:
                raise SemsafeError("no gamepad found")
            read_events = inputs.get_gamepad
        self.read_events = read_events
        self._raw = np.zeros(6)
        super().__init__(v_max, w_max)

    def poll(self) -> None:
        for event in self.read_events():
            if event.code in GAMEPAD_AXES:
                index, sign = GAMEPAD_AXES[event.code]
                self._raw[index] = sign * event.state / GAMEPAD_FULL_SCALE
        self._set(self._raw)
