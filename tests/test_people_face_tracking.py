"""A video pipeline follows each face from frame to frame instead of searching every head
region whole on every frame (face_recheck)."""

from __future__ import annotations

import pytest

from people_support import three_people_frame, vision_models  # noqa: F401 (fixture)

cv2 = pytest.importorskip("cv2")
pytest.importorskip("torch")
pytest.importorskip("skimage")


def _pipelines(models):  # type: ignore[no-untyped-def]
    from cogarch.tier4_skills.people.camera_pipeline import CameraPeoplePipeline
    from cogarch.tier4_skills.people.person_detector import make_person_detector

    def make(**options):  # type: ignore[no-untyped-def]
        detector = make_person_detector("ssdlite", models_dir=models, far_search="off")
        return CameraPeoplePipeline(detector, models_dir=models, **options)

    return make(), make(face_recheck=3)


def _count_searches(pipeline) -> list[float]:  # type: ignore[no-untyped-def]
    """Record the area of each searched region on ``pipeline`` (its own attribute)."""
    areas: list[float] = []
    faces = pipeline._faces

    def counted(gray, region, smallest, largest):  # type: ignore[no-untyped-def]
        areas.append((region[2] - region[0]) * (region[3] - region[1]))
        return faces(gray, region, smallest, largest)

    pipeline._faces = counted
    return areas


def _iou(a, b) -> float:  # type: ignore[no-untyped-def]
    from cogarch.tier4_skills.people.scenes import iou

    return iou(a, b)


def test_followed_faces_are_the_faces_a_whole_search_finds(vision_models):  # noqa: F811
    frame, _ = three_people_frame()
    still, video = _pipelines(vision_models)
    expected = sorted(p.face for p in still.detect(frame) if p.face is not None)
    assert len(expected) == 3
    areas = _count_searches(video)
    for i in range(4):
        people = video.detect(frame)
        got = sorted(p.face for p in people if p.face is not None)
        assert len(got) == 3 and all(_iou(a, b) > 0.7 for a, b in zip(got, expected)), i
        assert all(p.mood is not None for p in people if p.face is not None)
    whole, followed = areas[:3], areas[3:]
    # One whole search per person on the first frame, then only round each face, in a
    # region under a quarter of the whole one.
    assert len(followed) == 3 * 3
    assert max(followed) < min(whole) / 4


def test_a_face_lost_is_searched_whole_at_once_then_every_third_frame(vision_models):  # noqa: F811
    frame, _ = three_people_frame()
    still, video = _pipelines(vision_models)
    hidden = frame.copy()
    for person in still.detect(frame):  # turn each face upside down (the person stays)
        x1, y1, x2, y2 = (round(v) for v in person.face)
        hidden[y1:y2, x1:x2] = hidden[y1:y2, x1:x2][::-1].copy()
    seen = still.detect(hidden)
    n = len(seen)  # the person detector may lose some of them too
    assert n >= 1 and all(p.face is None for p in seen)
    areas = _count_searches(video)
    searches = []
    for image in (frame, hidden, hidden, hidden, hidden):
        before = len(areas)
        video.detect(image)
        searches.append(len(areas) - before)
    # Seen: 3 whole searches. Lost: a search round each face, once more in a wider window,
    # then a whole one at once. Then nothing for two frames, then the whole head regions again.
    assert searches == [3, 3 * n, 0, 0, n]


@pytest.mark.parametrize("value", [0, 2.5])
def test_bad_face_recheck_is_refused(vision_models, value):  # noqa: F811
    from cogarch.tier4_skills.people.camera_pipeline import CameraPeoplePipeline

    with pytest.raises(ValueError, match="face_recheck"):
        CameraPeoplePipeline(models_dir=vision_models, face_recheck=value)


def test_still_images_search_every_head_region_whole(vision_models):  # noqa: F811
    frame, _ = three_people_frame()
    still, _ = _pipelines(vision_models)
    areas = _count_searches(still)
    for _ in range(2):
        still.detect(frame)
    assert len(areas) == 6 and areas[3:] == areas[:3]
