"""Person, face and mood detectors and the camera pipeline on real photos shipped with scikit-image."""

from __future__ import annotations

import numpy as np
import pytest

from people_support import pipeline, rgb, three_people_frame, vision_models  # noqa: F401 (fixtures)

cv2 = pytest.importorskip("cv2")
pytest.importorskip("torch")
pytest.importorskip("skimage")


@pytest.fixture(scope="module")
def person_detector(pipeline):
    return pipeline.person_detector


def inside(point, box, margin=0.0):
    x, y = point
    return box[0] - margin <= x <= box[2] + margin and box[1] - margin <= y <= box[3] + margin


def test_astronaut_is_found_where_she_is_with_a_positive_face(pipeline):
    (person,) = pipeline.detect(rgb("astronaut"))
    x1, y1, x2, y2 = person.box
    # She fills the left 70 % of the 512 x 512 photo, head at the top, cut off at the bottom.
    assert person.score > 0.8
    assert x1 < 40 and 330 < x2 < 400 and y1 < 60 and y2 > 450
    assert inside((225, 115), person.face)  # her face is around (225, 115)
    assert 80 < person.face[2] - person.face[0] < 130
    assert person.mood == "positive" and person.mood_probabilities["positive"] > 0.9
    assert max(person.emotions, key=person.emotions.get) == "happy"
    assert sum(person.mood_probabilities.values()) == pytest.approx(1.0, abs=1e-5)


def test_cameraman_is_found_and_without_a_frontal_face_has_no_mood(pipeline):
    (person,) = pipeline.detect(rgb("camera"))
    assert person.score > 0.9
    cx = (person.box[0] + person.box[2]) / 2
    assert 100 < cx < 220 and person.box[3] > 450  # he stands left of centre, cut at the knees
    assert person.face is None and person.mood is None


@pytest.mark.parametrize("name", ["coffee", "chelsea", "rocket", "coins"])
def test_no_people_in_photos_without_people(person_detector, name):
    assert person_detector.detect(rgb(name)) == []


def test_three_people_in_a_row_each_with_their_own_happy_face(pipeline):
    frame, lefts = three_people_frame()
    people = sorted(pipeline.detect(frame), key=lambda p: p.box[0])
    assert len(people) == 3
    for person, left in zip(people, lefts):
        assert abs(person.box[0] - left) < 40
        assert person.face is not None and inside(
            ((person.face[0] + person.face[2]) / 2, (person.face[1] + person.face[3]) / 2),
            person.box)
        assert person.mood == "positive"
    faces = [p.face for p in people]
    assert len({round(f[0]) for f in faces}) == 3


def test_haar_finds_lfw_faces_and_not_the_lfw_non_faces():
    from skimage import data

    from cogarch.tier4_skills.people.face_detector import HaarFaceDetector

    detector = HaarFaceDetector()
    lfw = data.lfw_subset()  # 100 tight 25 x 25 face crops, then 100 non-faces

    def found(image):
        big = cv2.resize((image * 255).round().astype(np.uint8), (100, 100))
        # The faces fill about 100 px: no need to scan for smaller ones.
        return len(detector.detect(cv2.copyMakeBorder(big, 20, 20, 20, 20, cv2.BORDER_REPLICATE),
                                   min_size=40)) > 0

    assert sum(found(im) for im in lfw[:100]) >= 90
    assert sum(found(im) for im in lfw[100:]) <= 3


def test_face_search_in_a_region_is_in_image_coordinates():
    from cogarch.tier4_skills.people.face_detector import HaarFaceDetector

    gray = cv2.cvtColor(rgb("astronaut"), cv2.COLOR_RGB2GRAY)
    detector = HaarFaceDetector()
    (whole,) = detector.detect(gray)
    (part,) = detector.detect(gray, region=(120, 20, 340, 250), min_size=60, max_size=200)
    assert np.allclose(whole, part, atol=8)
    assert detector.detect(gray, region=(300, 300, 500, 500)) == []
    assert detector.detect(gray, region=(120, 20, 340, 250), min_size=150) == []


def test_face_only_close_up_becomes_a_person_with_frame_search(vision_models):  # noqa: F811
    from skimage import data

    from cogarch.tier4_skills.people.camera_pipeline import CameraPeoplePipeline

    face = cv2.resize((data.lfw_subset()[0] * 255).round().astype(np.uint8), (120, 120))
    image = np.stack([cv2.copyMakeBorder(face, 30, 30, 30, 30, cv2.BORDER_REPLICATE)] * 3, -1)
    people_only = CameraPeoplePipeline(models_dir=vision_models)
    assert people_only.detect(image) == []
    frame_search = CameraPeoplePipeline(models_dir=vision_models, face_search="frame")
    (person,) = frame_search.detect(image)
    assert person.face is not None and person.mood is not None
    assert inside(((person.face[0] + person.face[2]) / 2, (person.face[1] + person.face[3]) / 2),
                  person.box)


def test_mood_mapping_is_configurable(vision_models):  # noqa: F811
    from cogarch.errors import ConfigError
    from cogarch.tier4_skills.people.mood_detector import DEFAULT_MOOD_OF_EMOTION, MoodDetector

    gray = cv2.cvtColor(rgb("astronaut"), cv2.COLOR_RGB2GRAY)
    face = [(174.0, 64.0, 274.0, 164.0)]
    happy_is_negative = dict(DEFAULT_MOOD_OF_EMOTION, happy="negative", surprise="negative")
    (reading,) = MoodDetector(vision_models, happy_is_negative).read(gray, face)
    assert reading.mood == "negative"
    with pytest.raises(ConfigError, match="mood_of_emotion.happy"):
        MoodDetector(vision_models, dict(DEFAULT_MOOD_OF_EMOTION, happy="cheerful"))
    with pytest.raises(ConfigError, match="contempt"):
        MoodDetector(vision_models, dict(DEFAULT_MOOD_OF_EMOTION, contempt="negative"))
    missing = dict(DEFAULT_MOOD_OF_EMOTION)
    del missing["fear"]
    with pytest.raises(ConfigError, match="fear"):
        MoodDetector(vision_models, missing)


def test_hog_fallback_runs_and_reports_valid_boxes():
    from cogarch.tier4_skills.people.person_detector import make_person_detector

    image = rgb("coffee")
    for detection in make_person_detector("hog").detect(image):
        x1, y1, x2, y2 = detection.box
        assert 0 <= x1 < x2 <= image.shape[1] and 0 <= y1 < y2 <= image.shape[0]
        assert 0.5 <= detection.score <= 1.0


def test_unknown_detector_backend_names_the_known_ones():
    from cogarch.errors import WiringError
    from cogarch.tier4_skills.people.person_detector import make_person_detector

    with pytest.raises(WiringError, match="ssdlite"):
        make_person_detector("ssdlte")


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_onnx_backend_runs_a_yolo_v8_layout_model(tmp_path):
    """An ONNX model with the YOLOv8 output layout, built here with torch, goes through the
    letterbox, decoding and NMS back to image pixels."""
    torch = pytest.importorskip("torch")
    pytest.importorskip("onnx")
    from cogarch.tier4_skills.people.person_detector import OnnxPersonDetector

    class FixedYolo(torch.nn.Module):
        # Two overlapping person boxes and a low-score one: NMS keeps the best of the pair.
        def __init__(self):
            super().__init__()
            self.register_buffer("rows", torch.tensor([[160.0, 100.0, 80.0, 120.0, 0.9, 0.1],
                                                       [162.0, 101.0, 80.0, 120.0, 0.8, 0.1],
                                                       [40.0, 40.0, 20.0, 20.0, 0.2, 0.9]]))

        def forward(self, x):
            return self.rows.T.unsqueeze(0) + 0 * x.mean()

    path = tmp_path / "yolo.onnx"
    torch.onnx.export(FixedYolo(), torch.zeros(1, 3, 320, 320), str(path), dynamo=False)
    detector = OnnxPersonDetector(path, input_size=320)
    image = np.zeros((240, 640, 3), dtype=np.uint8)  # letterboxed with scale 0.5
    (found,) = detector.detect(image)
    assert found.score == pytest.approx(0.9)
    assert np.allclose(found.box, (240.0, 80.0, 400.0, 240.0), atol=1e-3)


def test_camera_pipeline_feeds_the_people_detector_skill(pipeline):
    """The paper's Figure 4 chain: image + depth -> person, face, mood -> 3D point -> map pose
    in the graph, through a robot adapter that runs the camera pipeline."""
    import math

    from cogarch.knowledge_graph.transforms import Transform
    from cogarch.runtime import Runtime
    from cogarch.tier4_skills.people.projection import CameraIntrinsics, depth_in_metres
    from cogarch.tier4_skills.people.skill import PeopleDetectorSkill

    image = rgb("astronaut")
    raw = np.full((512, 512), 4000, dtype=np.uint16)  # wall at 4 m
    raw[40:512, 40:340] = 2000  # the astronaut at 2 m
    depth, k = depth_in_metres(raw), CameraIntrinsics(500.0, 500.0, 255.5, 255.5)

    class CameraRobot:
        base_frame, radius = "base_link", 0.3

        def people_observations(self):
            people = pipeline.detect(image, depth, k)
            return pipeline.observations(people, stamp=runtime.clock.now())

    runtime = Runtime(robot=CameraRobot())
    graph = runtime.graph
    graph.set_transform("map", "odom", Transform.from_2d(0.0, 0.0, 0.0))
    graph.set_transform("odom", "base_link", Transform.from_2d(1.0, 2.0, math.pi / 2))
    graph.set_transform("base_link", "camera_link", Transform.from_xyz_rpy((0.0, 0.0, 1.2)))
    runtime.add(PeopleDetectorSkill())
    runtime.activate("people_detector")
    runtime.run(duration=0.25)
    assert graph.nodes("person") == ["person_1"]
    node = graph.node("person_1")
    assert node["mood"] == "positive" and node["mood_probabilities"]["positive"] > 0.9
    x, y, _ = graph.pose2d("person_1")
    # The robot at (1, 2) faces +y; she is 2 m ahead and a little to its left (-x in the map).
    assert y == pytest.approx(4.0, abs=0.01)
    assert 0.5 < x < 1.0
    assert node["velocity"] == pytest.approx([0.0, 0.0], abs=1e-6)


def test_camera_sensor_runs_the_pipeline_off_the_callers_thread(pipeline):
    from cogarch.tier4_skills.people.camera_sensor import CameraPeopleSensor
    from cogarch.tier4_skills.people.projection import CameraIntrinsics, depth_in_metres

    image = rgb("astronaut")
    raw = np.full((512, 512), 4000, dtype=np.uint16)
    raw[40:512, 40:340] = 2000
    with CameraPeopleSensor(pipeline, CameraIntrinsics(500.0, 500.0, 255.5, 255.5)) as sensor:
        assert sensor.people_observations() == []
        sensor.submit(image, depth_in_metres(raw), stamp=1.5)
        assert sensor.wait_idle(timeout=30)
        (obs,) = sensor.people_observations()
        assert obs.frame == "camera_link" and obs.stamp == 1.5 and obs.mood == "positive"
        assert obs.position[0] == pytest.approx(2.0)
        assert sensor.people_observations() == []  # each observation is given once
        # Frames arriving faster than the pipeline replace each other: the newest wins.
        results = [sensor.submit(image, depth_in_metres(raw), stamp=2.0 + i) for i in range(5)]
        assert sensor.wait_idle(timeout=30)
        stamps = [o.stamp for o in sensor.people_observations()]
        assert stamps[-1] == 6.0 and len(stamps) + sensor.dropped == 5
        assert results.count(False) == sensor.dropped
    with pytest.raises(RuntimeError, match="closed"):
        sensor.submit(image)


def test_camera_sensor_reports_a_pipeline_failure(pipeline):
    from cogarch.tier4_skills.people.camera_sensor import CameraPeopleSensor

    with CameraPeopleSensor(pipeline) as sensor:
        sensor.submit(np.zeros((10, 10), dtype=np.uint8))  # not an RGB image
        assert sensor.wait_idle(timeout=30)
        with pytest.raises(RuntimeError, match="camera people pipeline failed"):
            sensor.people_observations()
