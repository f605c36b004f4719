"""What a command writes while its episodes run: a rerun recording (``--record``) and a video (``--video``).

``twin rollout`` and ``twin eval`` share these options; :class:`EpisodeOutputs`
attaches both writers to one environment and reports what they wrote.
:class:`EvaluationRecordings` records every k-th periodic evaluation of a
training run.  rerun and the renderer are imported only when asked for, so the
CLI stays quick to start.
"""

from __future__ import annotations

import argparse
from contextlib import contextmanager
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--record", metavar="FILE.rrd", help="write the episodes to a rerun recording")
    parser.add_argument("--record-every", type=int, default=1, metavar="K",
                        help="record (and film) only every K-th episode")
    parser.add_argument("--poses-every", type=int, default=1, metavar="K",
                        help="physics twin: body poses every K control periods in the recording (default 1)")
    parser.add_argument("--video", metavar="FILE.mp4|FILE.gif",
                        help="physics twin: film the episodes from a fixed overhead camera (needs EGL or OSMesa)")
    parser.add_argument("--video-every", type=int, default=4, metavar="K",
                        help="a video frame every K control periods (default 4)")


class EpisodeOutputs:
    """The recording and the video of one environment's episodes."""

    def __init__(self, env, record: str | Path | None = None, video: str | Path | None = None, every: int = 1,
                 poses_every: int = 1, video_every: int = 4) -> None:
        self.writers = []
        if every < 1:
            raise ValueError(f"--record-every must be at least 1, got {every}")
        if record:
            from twin.viz.recorder import EpisodeRecorder

            self.writers.append(EpisodeRecorder(record, env, control_every=poses_every, every=every))
        if video:
            from twin.viz.video import NoGLBackend, VideoWriter

            try:
                self.writers.append(VideoWriter(video, env, control_every=video_every, every=every))
            except NoGLBackend as exc:
                raise ValueError(f"cannot write the video {video}: {exc}") from exc

    @classmethod
    def from_args(cls, args: argparse.Namespace, env) -> EpisodeOutputs:
        return cls(env, args.record, args.video, args.record_every, args.poses_every, args.video_every)

    def attach(self) -> None:
        for writer in self.writers:
            writer.attach()

    def close(self) -> list[str]:
        """Finish the files; one line per file saying what it holds."""
        for writer in self.writers:
            writer.close()
        return [writer.summary() for writer in self.writers]


class EvaluationRecordings:
    """Recordings of every k-th periodic evaluation of a training run.

    ``target`` ending in ``.rrd`` is one file for all of them; otherwise a directory with one
    ``eval-<episodes trained>.rrd`` per recorded evaluation.  Each evaluation's episodes are those its
    first environment runs.
    """

    def __init__(self, target: str | Path, every: int = 1, poses_every: int = 1) -> None:
        if every < 1:
            raise ValueError(f"--record-every-eval must be at least 1, got {every}")
        self.target, self.every, self.poses_every = Path(target), every, poses_every
        self.recorder = None
        self.paths: list[Path] = []

    @contextmanager
    def evaluation(self, env, index: int, episodes_trained: int):
        """Around the ``index``-th evaluation (0-based), after ``episodes_trained`` training episodes."""
        if index % self.every:
            yield
            return
        from twin.viz.recorder import EpisodeRecorder

        single = self.target.suffix == ".rrd"
        path = self.target if single else self.target / f"eval-{episodes_trained:07d}.rrd"
        if self.recorder is None or self.recorder.path != path or self.recorder.env is not env:
            self.close()
            self.recorder = EpisodeRecorder(path, env, control_every=self.poses_every)
            self.paths.append(path)
        self.recorder.attach()
        try:
            yield
        finally:
            self.recorder.detach()
            if not single:
                self.close()

    def close(self) -> None:
        if self.recorder is not None:
            self.recorder.close()
            self.recorder = None
