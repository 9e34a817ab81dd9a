"""A camera people sensor for real robots: runs the camera pipeline on a worker thread.

The pipeline needs tens of milliseconds per frame, longer than a scheduler tick may take.
The camera driver hands each frame to :meth:`CameraPeopleSensor.submit`. A worker thread
processes the newest one; frames that arrive while it is busy replace each other, so the
sensor never falls behind the camera. A robot adapter's ``people_observations()`` returns
:meth:`CameraPeopleSensor.people_observations`, and the people_detector skill reads it as it
reads the simulated sensor.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING

import numpy as np

from cogarch.observations import PersonObservation

if TYPE_CHECKING:
    from cogarch.tier4_skills.people.camera_pipeline import CameraPeoplePipeline
    from cogarch.tier4_skills.people.projection import CameraIntrinsics


class CameraPeopleSensor:
    """People observations from camera frames, computed off the caller's thread.

    Args:
        pipeline: the camera pipeline (its ``camera_frame`` names the observations' frame).
        intrinsics: the depth-registered camera's intrinsics. Without them, or without depth,
            people have no 3D point and give no observation.

    Attributes:
        processed: frames processed so far.
        dropped: frames replaced by a newer one before the worker reached them.
    """

    def __init__(self, pipeline: CameraPeoplePipeline,
                 intrinsics: CameraIntrinsics | None = None) -> None:
        self.pipeline = pipeline
        self.intrinsics = intrinsics
        self.processed = 0
        self.dropped = 0
        self._pending: tuple[np.ndarray, np.ndarray | None, float] | None = None
        self._found: list[PersonObservation] = []
        self._error: BaseException | None = None
        self._busy = False
        self._closed = False
        self._lock = threading.Condition()
        self._worker = threading.Thread(target=self._run, name="camera-people-sensor",
                                        daemon=True)
        self._worker.start()

    def submit(self, image: np.ndarray, depth: np.ndarray | None = None,
               stamp: float = 0.0) -> bool:
        """Queue a frame (RGB uint8, depth in metres registered to it, capture time).

        Returns:
            False when an older frame was still waiting and has been replaced.

        Raises:
            RuntimeError: the sensor is closed.
        """
        with self._lock:
            if self._closed:
                raise RuntimeError("camera people sensor is closed")
            replaced = self._pending is not None
            if replaced:
                self.dropped += 1
            self._pending = (image, depth, stamp)
            self._lock.notify_all()
        return not replaced

    def people_observations(self) -> list[PersonObservation]:
        """Observations found since the last call.

        Raises:
            Exception: the error that stopped the worker (so the skill fails with it).
        """
        with self._lock:
            if self._error is not None:
                raise RuntimeError(f"camera people pipeline failed: {self._error!r}") \
                    from self._error
            found, self._found = self._found, []
        return found

    def wait_idle(self, timeout: float | None = None) -> bool:
        """Block until every submitted frame is processed (for tests and shutdown)."""
        with self._lock:
            return self._lock.wait_for(
                lambda: (self._pending is None and not self._busy) or self._error is not None
                or self._closed, timeout)

    def close(self) -> None:
        """Stop the worker (a frame being processed is finished first)."""
        with self._lock:
            self._closed = True
            self._lock.notify_all()
        self._worker.join()

    def __enter__(self) -> CameraPeopleSensor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _run(self) -> None:
        while True:
            with self._lock:
                self._lock.wait_for(lambda: self._pending is not None or self._closed)
                if self._closed:
                    return
                image, depth, stamp = self._pending  # type: ignore[misc]
                self._pending = None
                self._busy = True
            try:
                people = self.pipeline.detect(image, depth if self.intrinsics else None,
                                              self.intrinsics)
                found = self.pipeline.observations(people, stamp)
            except Exception as exc:  # noqa: BLE001 - reported to the reader, not lost
                with self._lock:
                    self._error = exc
                    self._busy = False
                    self._lock.notify_all()
                return
            with self._lock:
                self._found.extend(found)
                self.processed += 1
                self._busy = False
                self._lock.notify_all()
