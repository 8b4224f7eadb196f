"""The studio's HTTP rules (flightmix.studio._server), through Starlette's TestClient: every
security rule refuses what it must, errors are one line of JSON, and a crash does not stop it."""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("starlette")
pytest.importorskip("httpx")

with warnings.catch_warnings():  # starlette 1.x: "install httpx2" (httpx works)
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient

from flightmix.studio import _api, build_app
from flightmix.studio._server import MAX_BODY_BYTES

PORT = 8765
TOKEN = "test-token"
ORIGIN = f"http://127.0.0.1:{PORT}"
GOOD = {"X-Flightmix-Token": TOKEN, "Origin": ORIGIN}
HEX_X = _api.example_texts()["hex_x"]


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    root = tmp_path / "dir"
    root.mkdir()
    (root / "a.yaml").write_text(HEX_X, encoding="utf-8")
    (tmp_path / "secret.yaml").write_text("secret: 1\n", encoding="utf-8")
    return root


@pytest.fixture
def client(folder: Path) -> TestClient:
    app = build_app(folder, host="127.0.0.1", port=PORT, token=TOKEN)
    return TestClient(app, base_url=f"http://127.0.0.1:{PORT}", raise_server_exceptions=False)


def post(client: TestClient, path: str, body: Any, headers: dict[str, str] | None = None) -> Any:
    return client.post(path, json=body, headers=GOOD if headers is None else headers)


def test_the_page_carries_the_token_and_the_api_answers(client: TestClient) -> None:
    page = client.get("/")
    assert page.status_code == 200
    assert f'<meta name="flightmix-token" content="{TOKEN}">' in page.text
    assert "__FLIGHTMIX_TOKEN__" not in page.text
    assert page.headers["x-frame-options"] == "DENY"
    assert "script-src 'self'" in page.headers["content-security-policy"]
    examples = client.get("/api/examples").json()
    assert "hex_x" in [a["name"] for a in examples["airframes"]]
    assert examples["files"] == [{"path": "a.yaml", "kind": "airframe"}]
    localhost = client.get("/api/examples", headers={"Host": f"localhost:{PORT}"})
    assert localhost.status_code == 200
    answer = post(client, "/api/check", {"params": "- {name: PRIMARY_MIXER, type: 6, value: 2}"})
    assert answer.status_code == 200 and "summary" in answer.json()


@pytest.mark.parametrize("host", ["evil.example:8765", f"127.0.0.1:{PORT + 1}", "127.0.0.1", ""])
def test_a_foreign_host_is_refused(client: TestClient, host: str) -> None:
    for answer in (
        client.get("/", headers={"Host": host}),
        client.get("/api/examples", headers={"Host": host}),
        client.get("/static/app.js", headers={"Host": host}),
        client.post("/api/check", json={"params": ""}, headers={**GOOD, "Host": host}),
    ):
        assert answer.status_code == 403
        assert "Host" in answer.json()["error"]


@pytest.mark.parametrize(
    "headers",
    [
        {"Origin": ORIGIN},  # no token
        {"X-Flightmix-Token": "wrong", "Origin": ORIGIN},
        {"X-Flightmix-Token": TOKEN},  # no Origin
        {"X-Flightmix-Token": TOKEN, "Origin": "http://evil.example"},
        {"X-Flightmix-Token": TOKEN, "Origin": f"http://127.0.0.1:{PORT + 1}"},
        {"X-Flightmix-Token": TOKEN, "Origin": "null"},
    ],
)
def test_a_post_without_the_token_and_the_pages_origin_is_refused(
    client: TestClient, headers: dict[str, str], folder: Path
) -> None:
    answer = post(client, "/api/save", {"path": "new.yaml", "text": "x: 1\n"}, headers)
    assert answer.status_code == 403 and answer.json()["error"].startswith("forbidden")
    assert not (folder / "new.yaml").exists()


def test_the_other_local_origin_is_the_page_too(client: TestClient) -> None:
    headers = {"X-Flightmix-Token": TOKEN, "Origin": f"http://localhost:{PORT}"}
    assert post(client, "/api/check", {"params": ""}, headers).status_code in (200, 400)


@pytest.mark.parametrize("path", ["../secret.yaml", "/etc/passwd", "sub/../../secret.yaml",
                                  "a\x00.yaml", "out.yaml"])  # fmt: skip
def test_a_path_outside_dir_is_refused(client: TestClient, folder: Path, path: str) -> None:
    os.symlink(folder.parent / "secret.yaml", folder / "out.yaml")  # a symlink out of DIR
    read = client.get("/api/file", params={"path": path})
    assert read.status_code == 403, read.text
    saved = post(client, "/api/save", {"path": path, "text": "x: 1\n", "overwrite": True})
    assert saved.status_code == 403
    assert (folder.parent / "secret.yaml").read_text(encoding="utf-8") == "secret: 1\n"


def test_a_symlinked_folder_out_of_dir_is_refused(client: TestClient, folder: Path) -> None:
    os.symlink(folder.parent, folder / "up")
    assert client.get("/api/file", params={"path": "up/secret.yaml"}).status_code == 403
    answer = post(client, "/api/save", {"path": "up/new.yaml", "text": "x: 1\n"})
    assert answer.status_code == 403 and not (folder.parent / "new.yaml").exists()
    assert [f["path"] for f in client.get("/api/examples").json()["files"]] == ["a.yaml"]


def test_save_writes_inside_dir_and_never_overwrites_unasked(
    client: TestClient, folder: Path
) -> None:
    answer = post(client, "/api/save", {"path": "mixer.yaml", "text": "- {name: A}\n"})
    assert answer.status_code == 200
    data = answer.json()
    assert data["written"] is True and data["path"] == "mixer.yaml"
    assert data["absolute_path"] == str(folder.resolve() / "mixer.yaml")
    assert "param_load_from_file" in data["load_commands"][0]
    again = post(client, "/api/save", {"path": "mixer.yaml", "text": "changed\n"})
    assert again.status_code == 409 and again.json()["exists"] is True
    assert (folder / "mixer.yaml").read_text(encoding="utf-8") == "- {name: A}\n"
    forced = post(client, "/api/save", {"path": "mixer.yaml", "text": "changed\n",
                                        "overwrite": True})  # fmt: skip
    assert forced.status_code == 200
    assert (folder / "mixer.yaml").read_text(encoding="utf-8") == "changed\n"
    assert sorted(p.name for p in folder.iterdir()) == ["a.yaml", "mixer.yaml"]  # no temp left
    not_yaml = post(client, "/api/save", {"path": "run.sh", "text": "x"})
    assert not_yaml.status_code == 403 and not (folder / "run.sh").exists()
    (folder / "notes.txt").write_text("private", encoding="utf-8")
    assert client.get("/api/file", params={"path": "notes.txt"}).status_code == 403
    (folder / "notes.txt").unlink()
    read = client.get("/api/file", params={"path": "mixer.yaml"}).json()
    assert read == {"path": "mixer.yaml", "text": "changed\n", "kind": "other"}
    assert client.get("/api/file", params={"path": "none.yaml"}).status_code == 404


def test_a_body_over_the_limit_is_refused(client: TestClient) -> None:
    big = {"params": "#" * (MAX_BODY_BYTES + 10)}
    answer = post(client, "/api/check", big)
    assert answer.status_code == 413 and "MB" in answer.json()["error"]


@pytest.mark.parametrize("content", [b"{not json", b"[1, 2]", b'{"params": NaN}', b"\xff\xfe"])
def test_a_body_that_is_not_a_json_object_is_400(client: TestClient, content: bytes) -> None:
    answer = client.post("/api/check", content=content,
                         headers={**GOOD, "Content-Type": "application/json"})  # fmt: skip
    assert answer.status_code == 400 and answer.json()["error"]


def test_bad_input_is_400_with_the_commands_line_and_its_field(client: TestClient) -> None:
    bad = HEX_X.replace("spin: CW}", "spin: sideways}", 1)
    answer = post(client, "/api/airframe", {"airframe": bad})
    assert answer.status_code == 400
    body = answer.json()
    assert body["field"] == "rotors[1].spin" and body["line"] == 15
    assert body["error"].startswith("airframe:15: rotors[1].spin: ")
    wrong_type = post(client, "/api/design", {"airframe": 12})
    assert wrong_type.status_code == 400 and wrong_type.json()["field"] == "airframe"


def test_a_crash_is_500_in_one_line_and_the_server_keeps_serving(
    client: TestClient, monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture[str]
) -> None:
    def crash(body: dict[str, Any]) -> dict[str, Any]:
        raise ZeroDivisionError("boom")

    monkeypatch.setattr(_api, "check", crash)
    answer = post(client, "/api/check", {"params": ""})
    assert answer.status_code == 500
    assert answer.json() == {"error": "internal error: ZeroDivisionError: boom"}
    err = capfd.readouterr().err
    assert "internal error in /api/check: ZeroDivisionError: boom" in err
    assert "Traceback" not in err
    monkeypatch.undo()
    assert post(client, "/api/check", {"params": ""}).status_code in (200, 400)
    assert client.get("/api/examples").status_code == 200


def test_no_board_is_404_and_unknown_pages_are_json(client: TestClient) -> None:
    answer = post(client, "/api/board/pull", {})
    assert answer.status_code == 404 and "--udp" in answer.json()["error"]
    assert client.get("/api/nothing").status_code == 404
    assert client.get("/api/design").status_code == 405
    assert client.get("/static/../_server.py").status_code in (403, 404)
    assert client.get("/static/nothing.js").status_code == 404


def test_the_board_panel_pulls_diffs_and_pushes_with_read_back(folder: Path) -> None:
    pytest.importorskip("pymavlink")
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "board"))
    from board_emulator import BoardEmulator

    from flightmix.studio import BoardSession

    params = _api.design({"airframe": HEX_X})["params"]
    with BoardEmulator() as emu:
        session = BoardSession(udp=f"127.0.0.1:{emu.address[1]}", timeout_s=2.0)
        app = build_app(folder, host="127.0.0.1", port=PORT, token=TOKEN, board=session)
        client = TestClient(app, base_url=f"http://127.0.0.1:{PORT}")
        target = client.get("/api/examples").json()["board"]
        assert target == {"target": f"udp:127.0.0.1:{emu.address[1]}"}
        pulled = post(client, "/api/board/pull", {}).json()
        assert "- {name: PRIMARY_MIXER, type: 6, value: " in pulled["params"]
        assert pulled["count"] > 300
        diff = post(client, "/api/board/diff", {"params": params}).json()
        assert diff["same"] is False
        assert "PRIMARY_MIXER" in [c["name"] for c in diff["diff"]]
        assert diff["text"].startswith("pushing the file to ")
        pushed = post(client, "/api/board/push", {"params": params})
        assert pushed.status_code == 200, pushed.text
        assert pushed.json()["verified"] is True
        assert emu.get("PRIMARY_MIXER") == 11
        assert post(client, "/api/board/diff", {"params": params}).json()["same"] is True
        wrong = "- {name: PRIMARY_MIXER, type: 6, value: 12}\n"  # check finds an error
        refused = post(client, "/api/board/push", {"params": wrong})
        assert refused.status_code == 400 and "flightmix check finds" in refused.json()["error"]
        assert emu.get("PRIMARY_MIXER") == 11


def test_the_files_of_dir_are_listed_with_their_kind(client: TestClient, folder: Path) -> None:
    (folder / "p.yaml").write_text("- {name: PRIMARY_MIXER, type: 6, value: 2}\n", encoding="utf-8")
    (folder / "s.yml").write_text("# a flight\nduration_s: 5\nevents: []\n", encoding="utf-8")
    (folder / "o.yaml").write_text("hello: 1\n", encoding="utf-8")
    (folder / ".hidden.yaml").write_text("x: 1\n", encoding="utf-8")
    (folder / "notes.txt").write_text("x", encoding="utf-8")
    (folder / "sub").mkdir()
    (folder / "sub" / "q.yaml").write_text("flightmix_airframe: 1\n", encoding="utf-8")
    files = client.get("/api/examples").json()["files"]
    assert files == [
        {"path": "a.yaml", "kind": "airframe"},
        {"path": "o.yaml", "kind": "other"},
        {"path": "p.yaml", "kind": "params"},
        {"path": "s.yml", "kind": "scenario"},
        {"path": "sub/q.yaml", "kind": "airframe"},
    ]
    opened = client.get("/api/file", params={"path": "sub/q.yaml"}).json()
    assert opened == {"path": "sub/q.yaml", "text": "flightmix_airframe: 1\n", "kind": "airframe"}
