"""People on a video stream: the person network on every Nth frame with boxes followed by optical
flow between (box_following), and the mood network in OpenCV's dnn module."""

from __future__ import annotations

import shutil
import sys

import numpy as np
import pytest

from people_support import rgb, three_people_frame, vision_models  # noqa: F401 (fixture)

cv2 = pytest.importorskip("cv2")
pytest.importorskip("torch")
pytest.importorskip("skimage")


def _gray(image):  # type: ignore[no-untyped-def]
    return cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)


def test_flow_follows_a_walker_and_loses_them_at_a_cut():
    from cogarch.tier4_skills.people.box_following import follow_boxes
    from cogarch.tier4_skills.people.scenes import iou, walking_video

    video = walking_video(240, 8, seed=3)
    assert video[0].box != video[-1].box  # the walker moves
    box = video[0].box
    for previous, current in zip(video, video[1:]):
        (box,) = follow_boxes(_gray(previous.image), _gray(current.image), [box])
        assert box is not None and iou(box, current.box) > 0.8
    # Another photo altogether: the points do not come back, the box is lost.
    coffee = cv2.resize(rgb("coffee"), (640, 480))
    assert follow_boxes(_gray(video[-1].image), _gray(coffee), [video[-1].box]) == [None]
    assert follow_boxes(_gray(coffee), _gray(coffee), []) == []


class _Counted:
    """The real SSDLite detector, counting its runs."""

    def __init__(self, detector):  # type: ignore[no-untyped-def]
        self.detector, self.runs = detector, 0

    def detect(self, image):  # type: ignore[no-untyped-def]
        self.runs += 1
        return self.detector.detect(image)


def test_the_network_runs_every_third_frame_and_every_frame_has_the_walker(vision_models):  # noqa: F811
    from cogarch.tier4_skills.people.box_following import FollowingPersonDetector
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector
    from cogarch.tier4_skills.people.scenes import iou, walking_video

    network = _Counted(SSDLitePersonDetector(vision_models, far_search="off"))
    following = FollowingPersonDetector(network, 3)
    for k, frame in enumerate(walking_video(300, 9, seed=1)):
        found = following.detect(frame.image)
        assert following.last_was_detection == (k % 3 == 0)
        assert max(iou(frame.box, d.box) for d in found) > 0.7, k
    assert network.runs == 3


def test_a_far_walker_is_followed_between_far_tiles(vision_models):  # noqa: F811
    from cogarch.tier4_skills.people.box_following import FollowingPersonDetector
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector
    from cogarch.tier4_skills.people.scenes import iou, walking_video

    network = SSDLitePersonDetector(vision_models, far_search="cycle", far_interval=1)
    following = FollowingPersonDetector(network, 3)
    hits, plain = [], []
    other = SSDLitePersonDetector(vision_models, far_search="cycle", far_interval=1)
    for frame in walking_video(180, 30, seed=1):
        hits.append(max((iou(frame.box, d.box) for d in following.detect(frame.image)),
                        default=0.0) >= 0.5)
        plain.append(max((iou(frame.box, d.box) for d in other.detect(frame.image)),
                         default=0.0) >= 0.5)
    first = hits.index(True)
    # Only the far tile over them finds a 180-px person (once a sweep of nine tiles); once
    # found, the box is followed on every frame until that tile comes round again.
    assert all(hits[first:])
    assert sum(plain) < len(plain) - first


def test_would_find_says_where_the_last_call_looked(vision_models):  # noqa: F811
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector

    detector = SSDLitePersonDetector(vision_models, far_search="cycle", far_interval=1)
    frame, _ = three_people_frame()
    detector.detect(frame)
    (tile,) = detector.last_far_tiles
    x1, y1, x2, y2 = tile
    inside = (x1 + 20, y1 + 20, x1 + 80, y1 + 150)
    assert detector.would_find(inside, 640, 480)
    assert detector.would_find((0, 0, 200, 400), 640, 480)  # tall: the whole view's
    elsewhere = (x2 + 60, y1 + 20, x2 + 120, y1 + 150)
    assert not any(t[0] <= elsewhere[0] and elsewhere[2] <= t[2]
                   for t in detector.last_far_tiles)
    assert not detector.would_find(elsewhere, 640, 480)
    assert detector.sweep_runs == len(detector.far_tiles(640, 480))


@pytest.mark.parametrize("options", [{"detect_every": 0}, {"detect_every": 1.5},
                                     {"max_unseen": 0}])
def test_bad_following_settings_are_refused(vision_models, options):  # noqa: F811
    from cogarch.tier4_skills.people.box_following import FollowingPersonDetector
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector

    with pytest.raises(ValueError, match=next(iter(options))):
        FollowingPersonDetector(SSDLitePersonDetector(vision_models), **options)


def _faces(vision_models):  # type: ignore[no-untyped-def]  # noqa: F811
    from cogarch.tier4_skills.people.camera_pipeline import CameraPeoplePipeline
    from cogarch.tier4_skills.people.person_detector import make_person_detector

    frame, _ = three_people_frame()
    pipeline = CameraPeoplePipeline(make_person_detector("ssdlite", models_dir=vision_models,
                                                         far_search="off"),
                                    models_dir=vision_models)
    return _gray(frame), [p.face for p in pipeline.detect(frame) if p.face is not None]


def test_the_mood_network_in_opencv_gives_torchs_outputs(vision_models):  # noqa: F811
    from cogarch.tier4_skills.people.mood_detector import MoodDetector

    gray, faces = _faces(vision_models)
    assert len(faces) == 3
    fast, reference = MoodDetector(vision_models), MoodDetector(vision_models, backend="torch")
    assert fast.backend == "opencv"
    for batch in (faces[:1], faces):
        assert np.abs(fast.expressions(gray, batch)
                      - reference.expressions(gray, batch)).max() < 1e-5
    assert [r.mood for r in fast.read(gray, faces)] == [r.mood for r in reference.read(gray, faces)]


def test_the_exported_network_is_kept_and_checked(vision_models, tmp_path, monkeypatch):  # noqa: F811
    from cogarch.errors import CogarchError, ConfigError
    from cogarch.tier4_skills.people.models import MOOD_MINI_XCEPTION
    from cogarch.tier4_skills.people.mood_detector import MoodDetector

    with pytest.raises(ConfigError, match="backend"):
        MoodDetector(vision_models, backend="keras")
    folder = tmp_path / MOOD_MINI_XCEPTION.name
    shutil.copytree(vision_models / MOOD_MINI_XCEPTION.name, folder)
    for old in folder.glob("*.onnx"):
        old.unlink()
    MoodDetector(tmp_path)  # exports it beside the weights
    (exported,) = folder.glob("*.onnx")
    monkeypatch.setitem(sys.modules, "onnx", None)  # import onnx now fails
    MoodDetector(tmp_path)  # read back: onnx is not needed
    exported.write_bytes(b"not a network")
    with pytest.raises(CogarchError, match="delete it"):
        MoodDetector(tmp_path)
    exported.unlink()
    with pytest.raises(CogarchError, match="onnx package"):
        MoodDetector(tmp_path)
    assert MoodDetector(tmp_path, backend="torch").backend == "torch"


def test_the_video_pipeline_as_shipped(vision_models):  # noqa: F811
    from cogarch.tier4_skills.people.box_following import (VIDEO_DETECT_EVERY,
                                                           FollowingPersonDetector)
    from cogarch.tier4_skills.people.camera_pipeline import video_pipeline
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector

    pipeline = video_pipeline(models_dir=vision_models)
    following = pipeline.person_detector
    assert isinstance(following, FollowingPersonDetector)
    assert following.detect_every == VIDEO_DETECT_EVERY and pipeline.face_recheck == 3
    assert (following.detector.far_search, following.detector.far_interval) == ("cycle", 1)
    every_frame = video_pipeline(models_dir=vision_models, detect_every=1).person_detector
    assert isinstance(every_frame, SSDLitePersonDetector) and every_frame.far_interval == 2
    frame, _ = three_people_frame()
    people = pipeline.detect(frame)
    assert len(people) == 3 and all(p.mood is not None for p in people)
    with pytest.raises(ValueError, match="detect_every"):
        video_pipeline(models_dir=vision_models, detect_every=0)
