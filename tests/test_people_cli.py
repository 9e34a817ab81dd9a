"""`cogarch perceive` and `cogarch models` on real photos, a synthetic depth image and bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from cogarch.cli import main
from people_support import rgb, vision_models  # noqa: F401 (fixture)

cv2 = pytest.importorskip("cv2")
pytest.importorskip("torch")
pytest.importorskip("skimage")


@pytest.fixture(scope="module")
def photos(tmp_path_factory):
    folder = tmp_path_factory.mktemp("photos")
    for name in ("astronaut", "coffee"):
        cv2.imwrite(str(folder / f"{name}.png"), cv2.cvtColor(rgb(name), cv2.COLOR_RGB2BGR))
    return folder


def test_perceive_image_json_and_annotated_output(photos, vision_models, tmp_path,  # noqa: F811
                                                  capsys):
    out = tmp_path / "annotated.png"
    assert main(["perceive", str(photos / "astronaut.png"), "--models-dir", str(vision_models),
                 "--json", "--out", str(out)]) == 0
    record = json.loads(capsys.readouterr().out)
    (person,) = record["people"]
    assert person["mood"] == "positive" and person["score"] > 0.8
    assert set(person["mood_probabilities"]) == {"positive", "neutral", "negative"}
    assert person["position"] is None  # no depth given
    annotated = cv2.cvtColor(cv2.imread(str(out)), cv2.COLOR_BGR2RGB)
    x1, y1, _, _ = (round(v) for v in person["box"])
    # The box edge is drawn in the positive colour.
    from cogarch.tier4_skills.people.commands import MOOD_COLOURS

    edge = annotated[y1 + 60, max(0, x1):max(0, x1) + 2].astype(int)
    assert np.abs(edge - np.array(MOOD_COLOURS["positive"])).max() <= 2


def test_perceive_with_depth_gives_the_3d_point(photos, vision_models, tmp_path,  # noqa: F811
                                                capsys):
    # A wall at 4 m, the astronaut's body at 2 m (16-bit PNG in millimetres).
    depth = np.full((512, 512), 4000, dtype=np.uint16)
    depth[40:512, 40:340] = 2000
    cv2.imwrite(str(tmp_path / "depth.png"), depth)
    assert main(["perceive", str(photos / "astronaut.png"), "--models-dir", str(vision_models),
                 "--depth", str(tmp_path / "depth.png"), "--intrinsics", "500,500,255.5,255.5",
                 "--json"]) == 0
    (person,) = json.loads(capsys.readouterr().out)["people"]
    x, y, z = person["position"]
    assert x == pytest.approx(2.0, abs=1e-6)  # forward
    assert y > 0  # she stands left of the image centre
    assert z > -0.5


def test_perceive_folder_prints_each_image(photos, vision_models, tmp_path, capsys):  # noqa: F811
    assert main(["perceive", str(photos), "--models-dir", str(vision_models),
                 "--out", str(tmp_path / "out")]) == 0
    text = capsys.readouterr().out
    assert "astronaut.png: 1 people" in text and "coffee.png: 0 people" in text
    assert "mood positive" in text
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["astronaut.png", "coffee.png"]
    assert main(["perceive", str(photos), "--models-dir", str(vision_models), "--json"]) == 0
    records = json.loads(capsys.readouterr().out)
    assert [len(r["people"]) for r in records] == [1, 0]


def test_perceive_video(vision_models, tmp_path, capsys):  # noqa: F811
    video = tmp_path / "clip.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 5, (512, 512))
    for name in ("astronaut", "coffee", "astronaut", "astronaut", "astronaut"):
        writer.write(cv2.cvtColor(cv2.resize(rgb(name), (512, 512)), cv2.COLOR_RGB2BGR))
    writer.release()
    # The person network on every frame: each frame's people.
    assert main(["perceive", str(video), "--models-dir", str(vision_models), "--json",
                 "--detect-every", "1"]) == 0
    records = json.loads(capsys.readouterr().out)
    assert [r["frame"] for r in records] == [0, 1, 2, 3, 4]
    assert [len(r["people"]) > 0 for r in records] == [True, False, True, True, True]
    # By default on every third frame, boxes followed between: the flow loses the astronaut
    # at the cut to the coffee (the network runs there at once and sees nobody); she comes
    # back between two runs and is found at the next, three frames later (frame 4).
    assert main(["perceive", str(video), "--models-dir", str(vision_models), "--json"]) == 0
    records = json.loads(capsys.readouterr().out)
    assert [len(r["people"]) > 0 for r in records] == [True, False, False, False, True]
    assert main(["perceive", str(video), "--models-dir", str(vision_models),
                 "--detect-every", "0"]) == 2
    assert "--detect-every" in capsys.readouterr().err


@pytest.mark.parametrize("extra, message", [
    (["--depth", "d.png"], "--depth needs --intrinsics"),
    (["--intrinsics", "1,2,3,4"], "--intrinsics is only used with --depth"),
    (["--depth", "missing.png", "--intrinsics", "500,500,1,1"], "no such depth image"),
    (["--depth", "d.png", "--intrinsics", "500,x,1,1"], "four numbers"),
    (["--detector", "onnx"], "--onnx-model"),
    (["--detector", "ssdlte"], "did you mean 'ssdlite'"),
])
def test_perceive_bad_arguments_are_exit_2(photos, tmp_path, capsys, extra, message):
    cv2.imwrite(str(tmp_path / "d.png"), np.zeros((4, 4), dtype=np.uint16))
    extra = [str(tmp_path / a) if a.endswith(".png") else a for a in extra]
    assert main(["perceive", str(photos / "astronaut.png"), *extra]) == 2
    assert message in capsys.readouterr().err


def test_perceive_depth_of_another_size_and_unreadable_image(photos, vision_models,  # noqa: F811
                                                             tmp_path, capsys):
    cv2.imwrite(str(tmp_path / "d.png"), np.zeros((4, 4), dtype=np.uint16))
    assert main(["perceive", str(photos / "astronaut.png"), "--models-dir", str(vision_models),
                 "--depth", str(tmp_path / "d.png"), "--intrinsics", "1,1,1,1"]) == 2
    assert "registered" in capsys.readouterr().err
    (tmp_path / "bad.png").write_text("not an image")
    assert main(["perceive", str(tmp_path / "bad.png"), "--models-dir",
                 str(vision_models)]) == 2
    assert "bad.png: cannot read this image" in capsys.readouterr().err


def test_perceive_without_models_says_how_to_fetch(photos, tmp_path, capsys):
    assert main(["perceive", str(photos / "astronaut.png"), "--models-dir",
                 str(tmp_path / "none")]) == 2
    assert "cogarch models fetch" in capsys.readouterr().err


def test_models_status(vision_models, tmp_path, capsys):  # noqa: F811
    assert main(["models", "status", "--dir", str(vision_models)]) == 0
    assert "person_ssdlite" in capsys.readouterr().out
    assert main(["models", "status", "--dir", str(tmp_path)]) == 1
    assert "missing" in capsys.readouterr().out


def test_base_cli_does_not_import_torch_or_cv2():
    code = ("import sys; from cogarch.cli import build_parser; build_parser(); "
            "import cogarch.tier4_skills.people.skill, cogarch.tier4_skills.people.models; "
            "import cogarch.tier4_skills.people.camera_pipeline; "
            "print(sorted(m for m in ('torch', 'cv2', 'h5py') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == "[]"


def _truncated_jpeg(path):
    ok, data = cv2.imencode(".jpg", cv2.cvtColor(rgb("astronaut"), cv2.COLOR_RGB2BGR))
    path.write_bytes(data.tobytes()[: len(data) // 2])
    return path


def test_a_truncated_jpeg_is_reported_as_damaged(tmp_path, vision_models, capsys):  # noqa: F811
    bad = _truncated_jpeg(tmp_path / "half.jpg")
    assert main(["perceive", str(bad), "--models-dir", str(vision_models)]) == 2
    err = capsys.readouterr().err
    assert "half.jpg" in err and "damaged" in err and "truncated JPEG" in err


def test_a_folder_with_one_bad_file_keeps_the_good_results(photos, tmp_path,  # noqa: F811
                                                           vision_models, capsys):
    folder = tmp_path / "mixed"
    folder.mkdir()
    for name in ("astronaut.png", "coffee.png"):
        (folder / name).write_bytes((photos / name).read_bytes())
    _truncated_jpeg(folder / "broken.jpg")
    assert main(["perceive", str(folder), "--models-dir", str(vision_models), "--json"]) == 1
    captured = capsys.readouterr()
    records = json.loads(captured.out)
    assert [r["source"].rsplit("/", 1)[-1] for r in records] == ["astronaut.png", "coffee.png"]
    assert len(records[0]["people"]) == 1
    assert "broken.jpg" in captured.err and "1 of 3 images" in captured.err
    assert main(["perceive", str(folder), "--models-dir", str(vision_models), "--json",
                 "--keep-going"]) == 0


@pytest.mark.parametrize("value", ["0", "-0.5", "1.5", "0.1"])
def test_score_threshold_out_of_range_is_refused(photos, value, capsys):
    assert main(["perceive", str(photos / "astronaut.png"), "--score-threshold", value]) == 2
    assert "--score-threshold" in capsys.readouterr().err


def test_out_with_unknown_extension_or_existing_folder_is_refused_before_work(photos, tmp_path,
                                                                             capsys):
    assert main(["perceive", str(photos / "astronaut.png"), "--out",
                 str(tmp_path / "a.xyz")]) == 2
    assert "'.xyz' is not one" in capsys.readouterr().err
    assert main(["perceive", str(photos / "astronaut.png"), "--out", str(tmp_path)]) == 2
    assert "existing folder" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_truncated_cached_model_is_named_and_status_says_damaged(tmp_path, photos,  # noqa: F811
                                                                  vision_models, capsys):
    import shutil

    cache = tmp_path / "models"
    shutil.copytree(vision_models, cache)
    graph = cache / "person_ssdlite" / "frozen_inference_graph.pb"
    graph.write_bytes(graph.read_bytes()[:100_000])
    assert main(["perceive", str(photos / "astronaut.png"), "--models-dir", str(cache)]) == 2
    err = capsys.readouterr().err
    assert "frozen_inference_graph.pb is damaged" in err and "fetch --force" in err
    assert main(["models", "status", "--dir", str(cache)]) == 1
    out = capsys.readouterr().out
    assert "damaged" in out and "person_ssdlite" in out
