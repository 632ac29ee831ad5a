"""A scripted perception module (thesis §5.1.1, Fig. 5.1): obstacle poses over time.

Stands in for the Kinect + ArUco node of §5.2: each obstacle has a track of key poses
(piecewise-linear motion between them) and the time it is first perceived; before that time it
is not in the perceived scene (an obstacle unknown at the start). ``scene_at(t)`` is the scene
the planners see at time t. Deterministic by construction, so runs and tests repeat exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.validation import as_vector
from taskqp.errors import TaskqpError
from taskqp.planning.scene import Scene, Solid


@dataclass(frozen=True)
class ObstacleTrack:
    """An obstacle's perceived motion: at ``keyframes[i][0]`` [s] its centre is
    ``keyframes[i][1]``, linear in between, constant before the first and after the last;
    ``appears_at`` [s] is when perception first sees it. No keyframes: it stays where it is."""

    obstacle: Solid
    keyframes: tuple[tuple[float, tuple[float, float, float]], ...] = ()
    appears_at: float = 0.0

    def __post_init__(self) -> None:
        frames = tuple(
            (float(t), tuple(as_vector(c, 3, f"{self.obstacle.name} keyframe"))) for t, c in self.keyframes
        )
        times = [t for t, _ in frames]
        if any(b <= a for a, b in zip(times[:-1], times[1:])):
            raise TaskqpError(f"{self.obstacle.name}: keyframe times must increase strictly, got {times}")
        object.__setattr__(self, "keyframes", frames)

    def centre_at(self, t: float) -> np.ndarray:
        """The obstacle's centre at a time (linear between keyframes, held outside them).

        Args:
            t: time [s].

        Returns:
            The centre (3,) [m].
        """
        if not self.keyframes:
            return self.obstacle.centre
        times = np.array([k[0] for k in self.keyframes])
        centres = np.array([k[1] for k in self.keyframes])
        return np.array([np.interp(t, times, centres[:, axis]) for axis in range(3)])

    def moving_between(self) -> tuple[float, float] | None:
        """When the obstacle moves.

        Returns:
            (first, last) keyframe time [s], or None for a static obstacle.
        """
        return (self.keyframes[0][0], self.keyframes[-1][0]) if len(self.keyframes) > 1 else None


class ScriptedPerception:
    """``ScriptedPerception(base, tracks)``: ``base`` gives the workspace and walls (and any
    obstacle without a track, always perceived); ``tracks`` the scripted obstacles."""

    def __init__(self, base: Scene, tracks=()) -> None:
        self.base = base
        self.tracks = tuple(tracks)
        names = [t.obstacle.name for t in self.tracks]
        clash = sorted(set(names) & set(base.obstacle_names) | {n for n in names if names.count(n) > 1})
        if clash:
            raise TaskqpError(
                f"obstacle names must be unique across the base scene and the tracks; repeated: {', '.join(clash)}"
            )

    @property
    def all_obstacle_names(self) -> tuple[str, ...]:
        """Every obstacle that is ever perceived (the local loop builds a task for each)."""
        return self.base.obstacle_names + tuple(t.obstacle.name for t in self.tracks)

    def scene_at(self, t: float) -> Scene:
        """The perceived scene at a time.

        Args:
            t: time [s].

        Returns:
            The :class:`Scene`: the base scene plus every track that has appeared, at its position.
        """
        seen = tuple(
            track.obstacle.moved_to(track.centre_at(t)) for track in self.tracks if t >= track.appears_at
        )
        return Scene(self.base.workspace, self.base.obstacles + seen, self.base.walls)
