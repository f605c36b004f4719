"""Attaching an output (a recording, a video) to an environment's macro engine and detaching it again."""

from __future__ import annotations


class EngineObserver:
    """An output that follows ``self.env``'s engine while attached (as one of its observers).

    A subclass says in :meth:`_follow_physics` how it starts and stops
    following the physics twin's control periods; detaching stops that too.
    """

    env: object

    def attach(self) -> None:
        if self not in self.env.engine.observers:
            self.env.engine.observers.append(self)

    def detach(self) -> None:
        if self in self.env.engine.observers:
            self.env.engine.observers.remove(self)
        self._follow_physics(False)

    def _follow_physics(self, on: bool) -> None:
        raise NotImplementedError(f"{type(self).__name__} must say how it follows the physics twin")
