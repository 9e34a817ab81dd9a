"""People perception up close (head-and-shoulders faces get a mood) and further away (far
people found), on real photos from scikit-image and matplotlib."""

from __future__ import annotations

import numpy as np
import pytest

from people_support import pipeline, rgb, vision_models  # noqa: F401 (fixtures)

cv2 = pytest.importorskip("cv2")
pytest.importorskip("torch")
pytest.importorskip("skimage")


def grace_hopper() -> np.ndarray:
    import matplotlib.cbook

    path = matplotlib.cbook.get_sample_data("grace_hopper.jpg", asfileobj=False)
    return cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)


def head_and_shoulders() -> list[tuple[str, np.ndarray]]:
    """Close-ups as a robot sees someone 0.5-1 m away: the face fills a third to half the frame."""
    astronaut = rgb("astronaut")
    return [("grace_hopper", grace_hopper()),
            ("astronaut close", np.ascontiguousarray(
                cv2.resize(astronaut[0:330, 60:420], (640, 480)))),
            ("astronaut very close", np.ascontiguousarray(
                cv2.resize(astronaut[20:280, 110:360], (640, 480))))]


@pytest.mark.parametrize("index", range(3))
def test_every_frontal_face_of_a_head_and_shoulders_close_up_gets_a_mood(pipeline, index):
    name, image = head_and_shoulders()[index]
    people = pipeline.detect(image)
    assert people, f"{name}: nobody found"
    with_face = [p for p in people if p.face is not None]
    assert len(with_face) == 1, f"{name}: {[p.to_dict() for p in people]}"
    person = with_face[0]
    assert person.mood is not None
    # The face is large: over a quarter of the image width.
    assert person.face[2] - person.face[0] > image.shape[1] / 4


def test_grace_hopper_reads_neutral_and_the_astronaut_happy(pipeline):
    (hopper,) = [p for p in pipeline.detect(grace_hopper()) if p.face is not None]
    assert hopper.mood == "neutral" and hopper.mood_probabilities["neutral"] > 0.8
    (astronaut,) = pipeline.detect(rgb("astronaut"))
    assert max(astronaut.emotions, key=astronaut.emotions.get) == "happy"


def test_face_crop_is_the_squared_box_grown_by_ten_pixels_as_fer_does():
    from cogarch.tier4_skills.people.mood_detector import FER_OFFSET, face_crop

    gray = np.arange(200 * 300, dtype=np.uint32).reshape(200, 300).astype(np.uint8)
    crop = face_crop(gray, (100.0, 50.0, 140.0, 110.0))  # 40 x 60: widened to 60 x 60
    assert crop.shape == (60 + 2 * FER_OFFSET, 60 + 2 * FER_OFFSET)
    assert np.array_equal(crop, gray[50 - 10:110 + 10, 90 - 10:150 + 10])
    # At the corner the crop keeps its size, filled with the mean of the bottom two rows.
    corner = face_crop(gray, (0.0, 0.0, 30.0, 30.0))
    assert corner.shape == (50, 50)
    assert np.all(corner[:10, :10] == round(float(gray[-2:].mean())))


def test_fer_crop_gives_the_reference_class_on_the_reference_images(pipeline):
    """The astronaut's Haar box read the fer way is happy, as fer's own model says (1.00)."""
    gray = cv2.cvtColor(rgb("astronaut"), cv2.COLOR_RGB2GRAY)
    faces = pipeline.face_detector.detect(gray)
    (reading,) = pipeline.mood_detector.read(gray, faces[:1])
    assert max(reading.emotions, key=reading.emotions.get) == "happy"


def test_a_standing_person_5_m_away_is_found(vision_models):  # noqa: F811
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector
    from cogarch.tier4_skills.people.scenes import iou, scenes

    # 1.7 m at 5 m with a 525 px focal length is 180 px tall in a 640 x 480 frame.
    far = SSDLitePersonDetector(vision_models)
    old = SSDLitePersonDetector(vision_models, far_search="off")
    frames = list(scenes((180,), 6, seed=3))
    found = sum(max((iou(s.box, d.box) for d in far.detect(s.image)), default=0) >= 0.5
                for s in frames)
    before = sum(max((iou(s.box, d.box) for d in old.detect(s.image)), default=0) >= 0.5
                 for s in frames)
    assert found >= 5 and found > before


def test_a_standing_person_8_m_away_is_found_by_the_enlarged_far_row(vision_models):  # noqa: F811
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector
    from cogarch.tier4_skills.people.scenes import iou, scenes

    # 1.7 m at 7-8 m is 110-130 px tall: the 300-pixel far row alone finds about half of them.
    both = SSDLitePersonDetector(vision_models)
    full_size_only = SSDLitePersonDetector(vision_models, far_scales=(1.0,))
    frames = list(scenes((120,), 8, seed=4))

    def found(detector: SSDLitePersonDetector) -> int:
        return sum(max((iou(s.box, d.box) for d in detector.detect(s.image)), default=0) >= 0.5
                   for s in frames)

    assert found(both) >= 6 and found(both) > found(full_size_only)


def test_far_rows_and_the_cycle_through_their_tiles(vision_models):  # noqa: F811
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector

    detector = SSDLitePersonDetector(vision_models, far_search="cycle", far_interval=2)
    tiles = detector.far_tiles(640, 480)
    sides = sorted({round(t[2] - t[0]) for t in tiles})
    assert sides == [200, 300] and len(tiles) == 9
    assert tiles[0][0] == 0 and max(t[2] for t in tiles) == 640
    runs: list[tuple[float, ...]] = []
    detector._run = lambda image, tile: runs.append(tile) or []  # type: ignore[method-assign]
    image = np.zeros((480, 640, 3), np.uint8)
    for _ in range(2 * len(tiles)):
        detector.detect(image)
    # Every call reads the whole view; every second call one far tile, each once a sweep.
    far_runs = [t for t in runs if t != (0.0, 0.0, 640.0, 480.0)]
    assert len(runs) == 3 * len(tiles) and sorted(far_runs) == sorted(tiles)


@pytest.mark.parametrize("options", [{"far_interval": 0}, {"far_interval": 1.5},
                                     {"far_scales": ()}, {"far_scales": (1.0, -0.5)}])
def test_bad_far_options_are_refused(vision_models, options):  # noqa: F811
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector

    with pytest.raises(ValueError, match="far_"):
        SSDLitePersonDetector(vision_models, **options)


def test_a_wide_image_is_read_in_4_by_3_tiles():
    from cogarch.tier4_skills.people.person_detector import view_tiles

    tiles = view_tiles(1451, 512)
    assert len(tiles) == 3
    assert all((t[2] - t[0]) / (t[3] - t[1]) <= 4 / 3 + 1e-9 for t in tiles)
    assert tiles[0][0] == 0 and tiles[-1][2] == 1451
    assert view_tiles(640, 480) == [(0.0, 0.0, 640.0, 480.0)]


@pytest.mark.parametrize("name", ["brick", "clock", "grass", "gravel", "moon", "rocket",
                                  "stereo_motorcycle", "hubble_deep_field"])
def test_no_people_in_people_free_photos_with_the_far_pass(vision_models, name):  # noqa: F811
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector
    from cogarch.tier4_skills.people.scenes import sample_photo

    assert SSDLitePersonDetector(vision_models).detect(sample_photo(name)) == []


def test_score_threshold_under_the_graph_floor_is_refused(vision_models):  # noqa: F811
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector

    with pytest.raises(ValueError, match=r"\[0.3, 1\]"):
        SSDLitePersonDetector(vision_models, score_threshold=0.1)


def test_a_far_person_touching_a_tile_edge_is_read_again_and_found(vision_models):  # noqa: F811
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector
    from cogarch.tier4_skills.people.scenes import background, cutout, iou, paste

    # 180 px (5 m) with the feet a pixel above the bottom of the 200-pixel far tiles (rows
    # 164-364): the far pass found them there but dropped the box as cut by the tile's edge.
    frame = background("rocket").copy()
    box = paste(frame, cutout("camera"), 180, 231, 363)
    before = SSDLitePersonDetector(vision_models, max_rereads=0)
    now = SSDLitePersonDetector(vision_models)
    assert max((iou(box, d.box) for d in before.detect(frame)), default=0) < 0.5
    assert max(iou(box, d.box) for d in now.detect(frame)) >= 0.5


@pytest.mark.parametrize("value", [-1, 1.5])
def test_bad_max_rereads_is_refused(vision_models, value):  # noqa: F811
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector

    with pytest.raises(ValueError, match="max_rereads"):
        SSDLitePersonDetector(vision_models, max_rereads=value)
