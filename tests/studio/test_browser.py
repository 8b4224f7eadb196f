"""The studio in a real browser: headless Debian chromium driven by Playwright.

Each test opens a fresh page on one live studio (tests/studio/conftest.py) and uses the page's
stable handles (``data-testid``, docs/studio.md); the page fixture fails a test whose page logged
a console error. The security tests talk HTTP to the same live server directly.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from live_studio import LiveStudio, page_token, request

#: Generous: the first flight of a fresh install compiles the simulator (about 15 s, longer on
#: a busy machine); a design or a check takes well under a second.
FLY_TIMEOUT_MS = 180_000
DESIGN_TIMEOUT_MS = 60_000


def _expect() -> Any:
    from playwright.sync_api import expect

    return expect


def _pick_hex_x(page: Any) -> None:
    page.get_by_test_id("example-select").select_option("hex_x")
    columns = page.get_by_test_id("mixer-matrix").locator("th[scope=col]")
    _expect()(columns).to_have_count(6, timeout=DESIGN_TIMEOUT_MS)


def _fly(page: Any, scenario: str = "hover") -> Any:
    """Pick ``scenario``, press Fly; the verdict's locator."""
    page.get_by_test_id("scenario-select").select_option(scenario)
    page.get_by_test_id("fly-button").click()
    return page.get_by_test_id("sim-verdict")


def test_picking_hex_x_designs_six_outputs(page: Any) -> None:
    expect = _expect()
    _pick_hex_x(page)
    matrix = page.get_by_test_id("mixer-matrix")
    expect(matrix.locator("th[scope=col]").first).to_have_text("out 0 (M)")
    rows = [matrix.locator("th[scope=row]").nth(k).inner_text() for k in range(2, 8)]
    assert rows == ["Fx", "Fy", "Fz", "Qx", "Qy", "Qz"]
    # the top view draws the six rotors, and the example's own mixer checks clean
    expect(page.get_by_test_id("layout-view").locator("g.rotor")).to_have_count(6)
    expect(page.get_by_test_id("rotor-spin-0")).to_have_value("CCW")
    expect(page.get_by_test_id("check-summary")).to_contain_text("0 errors")
    expect(page.get_by_test_id("findings").locator("[data-severity=error]")).to_have_count(0)


def test_flying_hover_flies(page: Any) -> None:
    expect = _expect()
    _pick_hex_x(page)
    verdict = _fly(page)
    expect(verdict).to_contain_text("flew", timeout=FLY_TIMEOUT_MS)
    expect(page.get_by_test_id("criteria").locator("tbody tr").first).to_be_visible()
    expect(page.get_by_test_id("plots").locator("svg")).to_have_count(3)


def test_a_mixer_with_a_reversed_spin_is_not_flown(page: Any, console_errors: list[str]) -> None:
    """The "no" on a real broken set-up: hex_x's mixer on the airframe with rotor 0 reversed is
    refused by the preflight check, and the page says "not flown", never "flew"."""
    expect = _expect()
    _pick_hex_x(page)
    page.get_by_test_id("rotor-spin-0").select_option("CW")
    finding = page.get_by_test_id("findings").locator("[data-severity=error]")
    expect(finding.first).to_contain_text("airframe-spin-reversed", timeout=DESIGN_TIMEOUT_MS)
    verdict = _fly(page)
    expect(verdict).to_contain_text("not flown", timeout=FLY_TIMEOUT_MS)
    expect(verdict).not_to_contain_text("flew")
    expect(page.get_by_test_id("sim-refusal")).to_contain_text("airframe-spin-reversed")
    _forgive(console_errors, 400, "/api/sim")


def test_a_vehicle_too_heavy_to_lift_does_not_take_off(page: Any) -> None:
    """The other "no": hex_x designed at 26 kg (its rotors lift about 8 kg) does not take off."""
    expect = _expect()
    _pick_hex_x(page)
    page.locator("#airframe-form input[data-field='mass_kg']").fill("26")
    page.get_by_test_id("design-button").click()
    expect(page.get_by_test_id("params-text")).to_contain_text(
        "PRI_MIXER", timeout=DESIGN_TIMEOUT_MS
    )
    verdict = _fly(page)
    expect(verdict).to_contain_text("did-not-take-off", timeout=FLY_TIMEOUT_MS)
    expect(verdict).not_to_contain_text("flew")


def test_reversing_a_spin_is_an_error_without_a_redesign(page: Any) -> None:
    expect = _expect()
    _pick_hex_x(page)
    params_before = page.get_by_test_id("params-text").text_content()
    page.get_by_test_id("rotor-spin-0").select_option("CW")
    finding = page.get_by_test_id("findings").locator("[data-severity=error]")
    expect(finding.first).to_be_visible(timeout=DESIGN_TIMEOUT_MS)
    expect(finding.first).to_contain_text("airframe-spin-reversed")
    # the top view follows the edit; the Mixer panel keeps the mixer as designed
    expect(page.locator("#layout-view g.rotor[data-output='0']")).to_have_attribute(
        "data-spin", "CW"
    )
    assert page.get_by_test_id("params-text").text_content() == params_before
    # "Design mixer" redesigns for the edited airframe: the error goes away
    page.get_by_test_id("design-button").click()
    expect(finding).to_have_count(0, timeout=DESIGN_TIMEOUT_MS)


def _forgive(console_errors: list[str], status: int, path: str) -> None:
    """Drop chromium's note of the HTTP error the test provoked on purpose."""
    noted = [e for e in console_errors if f"status of {status}" in e and e.endswith(f"{path})")]
    assert noted, f"no HTTP {status} answer from {path} was noted: {console_errors}"
    for e in noted:
        console_errors.remove(e)


def test_an_airframe_error_is_shown_at_its_field(page: Any, console_errors: list[str]) -> None:
    expect = _expect()
    _pick_hex_x(page)
    mass = page.locator("#airframe-form input[data-field='mass_kg']")
    mass.fill("")
    expect(mass).to_have_attribute("aria-invalid", "true", timeout=DESIGN_TIMEOUT_MS)
    expect(page.get_by_test_id("field-error")).to_contain_text("mass_kg")
    expect(page.get_by_test_id("status")).to_contain_text("mass_kg")
    mass.fill("2.6")
    expect(mass).not_to_have_attribute("aria-invalid", "true", timeout=DESIGN_TIMEOUT_MS)
    expect(page.get_by_test_id("field-error")).to_have_count(0)
    # a field outside the form's own inputs is marked on the "other fields" JSON
    other = page.get_by_test_id("other-fields")
    text = other.input_value()
    other.fill(text.replace('"inertia_kg_m2": [\n  0.04,', '"inertia_kg_m2": [', 1))
    expect(other).to_have_attribute("aria-invalid", "true", timeout=DESIGN_TIMEOUT_MS)
    expect(page.get_by_test_id("field-error")).to_contain_text("inertia_kg_m2")
    other.fill(text)
    expect(page.get_by_test_id("field-error")).to_have_count(0, timeout=DESIGN_TIMEOUT_MS)
    _forgive(console_errors, 400, "/api/airframe")


def test_saved_file_checks_clean(page: Any, studio: LiveStudio) -> None:
    expect = _expect()
    _pick_hex_x(page)
    page.get_by_test_id("save-path").fill("hex-studio.yaml")
    page.get_by_test_id("save-params-button").click()
    commands = page.get_by_test_id("load-commands")
    expect(commands).to_contain_text("ros2 service call /param_load_from_file", timeout=30_000)
    expect(commands).to_contain_text("hex-studio.yaml")
    expect(commands).to_contain_text("ros2 service call /param_write std_srvs/srv/Trigger")
    saved = studio.root / "hex-studio.yaml"
    assert saved.is_file()
    res = subprocess.run(
        [sys.executable, "-m", "flightmix", "check", str(saved)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    last = res.stdout.strip().splitlines()[-1]
    assert re.match(r"0 errors, 0 warnings", last), res.stdout


def test_saving_over_a_file_asks_first(
    page: Any, studio: LiveStudio, console_errors: list[str]
) -> None:
    expect = _expect()
    existing = studio.root / "taken.yaml"
    existing.write_text("# the user's own file\n", encoding="utf-8")
    _pick_hex_x(page)
    page.get_by_test_id("save-path").fill("taken.yaml")
    questions: list[str] = []

    def answer(dialog: Any, accept: bool) -> None:
        questions.append(dialog.message)
        dialog.accept() if accept else dialog.dismiss()

    page.once("dialog", lambda dialog: answer(dialog, False))
    page.get_by_test_id("save-params-button").click()
    expect(page.get_by_test_id("status")).to_contain_text("not saved", timeout=30_000)
    assert existing.read_text(encoding="utf-8") == "# the user's own file\n"
    page.once("dialog", lambda dialog: answer(dialog, True))
    page.get_by_test_id("save-params-button").click()
    expect(page.get_by_test_id("load-commands")).to_contain_text("taken.yaml", timeout=30_000)
    assert "PRIMARY_MIXER" in existing.read_text(encoding="utf-8")
    assert len(questions) == 2 and all("taken.yaml" in q for q in questions)
    _forgive(console_errors, 409, "/api/save")


def test_an_empty_frame_with_four_rotors_designs_a_quad(page: Any) -> None:
    expect = _expect()
    page.get_by_test_id("empty-button").click()
    expect(page.get_by_test_id("check-summary")).to_contain_text("add rotors")
    for _ in range(4):  # 45, 135, 225, 315 degrees, spins alternating: a quad X
        page.get_by_test_id("add-rotor").click()
    expect(page.get_by_test_id("layout-view").locator("g.rotor")).to_have_count(
        4, timeout=DESIGN_TIMEOUT_MS
    )
    page.get_by_test_id("design-button").click()
    columns = page.get_by_test_id("mixer-matrix").locator("th[scope=col]")
    expect(columns).to_have_count(4, timeout=DESIGN_TIMEOUT_MS)
    expect(page.get_by_test_id("check-summary")).to_contain_text("0 errors")


def test_files_in_the_folder_load(page: Any, studio: LiveStudio) -> None:
    expect = _expect()
    source = Path(__file__).resolve().parents[2] / "examples" / "airframes" / "quad_x.yaml"
    (studio.root / "my-quad.yaml").write_text(source.read_text(encoding="utf-8"))
    page.reload()
    page.get_by_test_id("file-select").select_option("my-quad.yaml")
    expect(page.locator("#rotor-rows tr")).to_have_count(4, timeout=DESIGN_TIMEOUT_MS)
    page.get_by_test_id("design-button").click()
    columns = page.get_by_test_id("mixer-matrix").locator("th[scope=col]")
    expect(columns).to_have_count(4, timeout=DESIGN_TIMEOUT_MS)
    page.get_by_test_id("save-path").fill("my-quad-params.yaml")
    page.get_by_test_id("save-params-button").click()
    expect(page.get_by_test_id("load-commands")).to_contain_text(str(studio.root / "my-quad"))
    # a parameter file goes into the Mixer panel, its matrix read from the file
    page.get_by_test_id("example-select").select_option("hex_x")
    expect(columns).to_have_count(6, timeout=DESIGN_TIMEOUT_MS)
    page.get_by_test_id("file-select").select_option("my-quad-params.yaml")
    expect(page.get_by_test_id("mixer-source")).to_contain_text("my-quad-params.yaml")
    expect(columns).to_have_count(4, timeout=DESIGN_TIMEOUT_MS)


def test_a_scenario_file_in_the_folder_flies(page: Any, studio: LiveStudio) -> None:
    expect = _expect()
    source = Path(__file__).resolve().parents[2] / "examples" / "scenarios" / "roll-doublet.yaml"
    (studio.root / "my-doublet.yaml").write_text(source.read_text(encoding="utf-8"))
    page.reload()
    _pick_hex_x(page)
    verdict = _fly(page, "file:my-doublet.yaml")
    expect(verdict).to_contain_text("flew", timeout=FLY_TIMEOUT_MS)
    expect(verdict).to_contain_text("roll-doublet")


def test_a_canned_mixer_is_checked_on_its_airframe(page: Any) -> None:
    expect = _expect()
    page.get_by_test_id("canned-select").select_option("QUAD_X")
    expect(page.get_by_test_id("mixer-source")).to_contain_text("QUAD_X")
    expect(page.locator("#rotor-rows tr")).to_have_count(4, timeout=DESIGN_TIMEOUT_MS)
    expect(page.get_by_test_id("check-summary")).to_contain_text("0 errors", timeout=30_000)


def test_switching_examples_checks_each_with_its_own_mixer(page: Any) -> None:
    expect = _expect()
    _pick_hex_x(page)
    page.get_by_test_id("example-select").select_option("fixedwing_aetr")
    expect(page.get_by_test_id("mixer-source")).to_contain_text(
        "fixedwing-aetr", timeout=DESIGN_TIMEOUT_MS
    )
    # the authority analysis is for multirotors: said, not asked of the server
    expect(page.get_by_test_id("authority-view")).to_contain_text("multirotors")
    page.wait_for_timeout(1500)  # any live answer for hex_x's mixer would have come by now
    expect(page.get_by_test_id("check-summary")).to_contain_text("0 errors")
    expect(page.get_by_test_id("findings").locator("[data-severity=error]")).to_have_count(0)


def test_every_example_designs_and_checks_clean(page: Any) -> None:
    expect = _expect()
    select = page.get_by_test_id("example-select")
    expect(select.locator("option[value=hex_x]")).to_have_count(1, timeout=DESIGN_TIMEOUT_MS)
    names = [n for n in select.locator("option").evaluate_all("os => os.map(o => o.value)") if n]
    assert len(names) >= 11
    for name in names:
        select.select_option(name)
        expect(page.get_by_test_id("mixer-source")).to_contain_text(
            "designed from", timeout=DESIGN_TIMEOUT_MS
        )
        expect(page.get_by_test_id("check-summary")).to_contain_text("0 errors")
        rotors = page.locator("#rotor-rows tr").count()
        expect(page.get_by_test_id("layout-view").locator("g.rotor")).to_have_count(rotors)


def test_monte_carlo_and_a_degraded_design(page: Any) -> None:
    expect = _expect()
    _pick_hex_x(page)
    page.get_by_test_id("mc-count").fill("3")
    page.get_by_test_id("mc-button").click()
    expect(page.get_by_test_id("mc-summary")).to_contain_text("flew 3", timeout=FLY_TIMEOUT_MS)
    # a hexacopter loses yaw with a motor: refused, then designed giving up yaw
    page.get_by_test_id("degraded-button-0").click()
    expect(page.get_by_test_id("degraded-refused")).to_be_visible(timeout=DESIGN_TIMEOUT_MS)
    page.get_by_test_id("degraded-give-up").click()
    use = page.get_by_test_id("use-degraded")
    expect(use).to_be_visible(timeout=DESIGN_TIMEOUT_MS)
    expect(page.get_by_test_id("degraded-matrix").locator("th[scope=col]")).to_have_count(5)
    use.click()
    columns = page.get_by_test_id("mixer-matrix").locator("th[scope=col]")
    expect(columns).to_have_count(5)
    expect(page.get_by_test_id("mixer-source")).to_contain_text("without output 0")


def test_keyboard_only(page: Any) -> None:
    expect = _expect()

    def tab_to(testid: str, limit: int) -> None:
        for _ in range(limit):
            page.keyboard.press("Tab")
            if page.evaluate("document.activeElement.dataset.testid") == testid:
                return
        pytest.fail(f"{testid} is not reachable with Tab")

    options = page.get_by_test_id("example-select").locator("option[value=hex_x]")
    expect(options).to_have_count(1, timeout=DESIGN_TIMEOUT_MS)  # the examples have come
    tab_to("example-select", 20)
    for _ in range(30):  # choose with the arrow keys, as a keyboard user does
        if page.get_by_test_id("example-select").input_value() == "hex_x":
            break
        page.keyboard.press("ArrowDown")
    assert page.get_by_test_id("example-select").input_value() == "hex_x"
    columns = page.get_by_test_id("mixer-matrix").locator("th[scope=col]")
    expect(columns).to_have_count(6, timeout=DESIGN_TIMEOUT_MS)
    tab_to("fly-button", 400)
    page.keyboard.press("Enter")
    expect(page.get_by_test_id("sim-verdict")).to_contain_text("flew", timeout=FLY_TIMEOUT_MS)


def test_every_button_is_a_button_and_every_control_is_named(page: Any) -> None:
    _pick_hex_x(page)
    unnamed = page.evaluate(
        """() => [...document.querySelectorAll('input, select, textarea, button')]
            .filter((e) => !e.closest('[hidden]'))
            .filter((e) => !(e.labels && e.labels.length) && !e.getAttribute('aria-label')
                           && !(e.tagName === 'BUTTON' && e.textContent.trim()))
            .map((e) => e.outerHTML.slice(0, 80))"""
    )
    assert unnamed == []
    clickable = page.evaluate(
        "() => [...document.querySelectorAll('[onclick], [onsubmit], a:not([href])')].length"
    )
    assert clickable == 0


# ---------------------------------------------------------------- security, over plain HTTP


CHECK_BODY = {"params": "- {name: PRIMARY_MIXER, type: 6, value: 2}\n", "airframe": None}


def test_the_page_own_requests_pass(studio: LiveStudio) -> None:
    headers = {"X-Flightmix-Token": page_token(studio), "Origin": studio.origin}
    status, answer = request(studio, "POST", "/api/check", CHECK_BODY, headers)
    assert status == 200, answer


def test_a_foreign_host_is_refused(studio: LiveStudio) -> None:
    status, answer = request(studio, "GET", "/", headers={"Host": f"evil.example:{studio.port}"})
    assert status == 403
    status, answer = request(
        studio, "GET", "/api/examples", headers={"Host": f"evil.example:{studio.port}"}
    )
    assert status == 403
    assert isinstance(answer, dict) and answer.get("error")


def test_a_post_without_the_token_is_refused(studio: LiveStudio) -> None:
    status, answer = request(studio, "POST", "/api/check", CHECK_BODY, {"Origin": studio.origin})
    assert status == 403
    assert isinstance(answer, dict) and answer.get("error")
    status, _ = request(
        studio,
        "POST",
        "/api/check",
        CHECK_BODY,
        {"Origin": studio.origin, "X-Flightmix-Token": "x"},
    )
    assert status == 403


def test_a_foreign_origin_is_refused(studio: LiveStudio) -> None:
    headers = {"X-Flightmix-Token": page_token(studio), "Origin": "http://evil.example"}
    status, answer = request(studio, "POST", "/api/check", CHECK_BODY, headers)
    assert status == 403
    assert isinstance(answer, dict) and answer.get("error")
    status, _ = request(
        studio, "POST", "/api/check", CHECK_BODY, {"X-Flightmix-Token": page_token(studio)}
    )
    assert status == 403, "a POST without an Origin"


def test_a_path_outside_the_folder_is_refused(studio: LiveStudio) -> None:
    for path in ("../x", "%2e%2e/x", "/etc/passwd"):
        status, answer = request(studio, "GET", f"/api/file?path={path}")
        assert status == 403, (path, answer)
    headers = {"X-Flightmix-Token": page_token(studio), "Origin": studio.origin}
    body = {"path": "../escape.yaml", "text": "x: 1\n", "overwrite": False}
    status, _ = request(studio, "POST", "/api/save", body, headers)
    assert status == 403
    assert not (studio.root.parent / "escape.yaml").exists()
