"""The one error tree (flightmix.errors): every class, its built-in base, old import paths, and
no bare ValueError/TypeError raised by flightmix code."""

from __future__ import annotations

import ast
from collections.abc import Callable
from pathlib import Path

import pytest

import flightmix
from flightmix import errors
from flightmix.params._paramset import ParamSet

SRC = Path(__file__).resolve().parents[1] / "src" / "flightmix"

#: Each error class and the built-in it must also derive from.
BUILTIN_OF = {
    "ParamError": ValueError,
    "ParamFileError": ValueError,
    "CheckInputError": ValueError,
    "MixerError": ValueError,
    "CommandFileError": ValueError,
    "OutputExistsError": FileExistsError,
    "OutputPathError": ValueError,
    "AirframeError": ValueError,
    "DesignError": ValueError,
    "BoardError": ValueError,
    "PlotError": ValueError,
    "PlotUnavailableError": ImportError,
    "ArgumentTypeError": TypeError,
    "AllocationError": ValueError,
    "ArmingError": RuntimeError,
    "AuthorityError": ValueError,
    "BoardLinkError": ConnectionError,
    "BoardRefusedError": RuntimeError,
    "ControllerInputError": ValueError,
    "FormatError": ValueError,
    "OutputWriteError": OSError,
    "ScenarioError": ValueError,
    "SimError": ValueError,
    "StudioError": RuntimeError,
    "StudioFileMissingError": FileNotFoundError,
    "StudioPathError": PermissionError,
    "StudioRequestError": ValueError,
}

#: Old import paths that must keep working: module -> names re-exported there.
OLD_PATHS = {
    "flightmix": ["FlightmixError", "MixerError", "ParamError", "ParamFileError"],
    "flightmix.model._airframe": ["AirframeError"],
    "flightmix.design._design": ["DesignError"],
    "flightmix.design": ["AirframeError", "DesignError"],
    "flightmix.firmware._boards": ["BoardError"],
    "flightmix.plot": ["PlotError", "PlotUnavailableError"],
    "flightmix.check._scan": ["CheckInputError"],
    "flightmix.check": ["CheckInputError"],
}


@pytest.mark.parametrize("name", sorted(BUILTIN_OF))
def test_every_error_derives_from_flightmix_error_and_its_builtin(name: str) -> None:
    cls = getattr(errors, name)
    assert issubclass(cls, errors.FlightmixError)
    assert issubclass(cls, BUILTIN_OF[name])
    assert name in errors.__all__
    assert str(cls("f.yaml:3: X: bad")) == "f.yaml:3: X: bad"


def test_every_error_class_is_defined_in_errors_only() -> None:
    defined = {}
    for path in SRC.rglob("*.py"):
        if "_dialect" in path.parts:  # pymavlink's generated module (its MAVError is its own)
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef) and node.name.endswith("Error"):
                defined.setdefault(node.name, []).append(path.relative_to(SRC).as_posix())
    private = {k for k in defined if k.startswith("_")}
    assert {k: v for k, v in defined.items() if k not in private} == {
        k: ["errors.py"] for k in [*BUILTIN_OF, "FlightmixError"]
    }


@pytest.mark.parametrize("module", sorted(OLD_PATHS))
def test_old_import_paths(module: str) -> None:
    import importlib

    mod = importlib.import_module(module)
    for name in OLD_PATHS[module]:
        assert getattr(mod, name) is getattr(errors, name), (module, name)


def test_no_bare_value_or_type_error_is_raised() -> None:
    """flightmix raises its own errors; a bare ``raise ValueError(...)`` is only allowed where it is
    caught at once (marked ``# caught below``)."""
    offenders = []
    for path in SRC.rglob("*.py"):
        lines = path.read_text(encoding="utf-8").splitlines()
        for node in ast.walk(ast.parse("\n".join(lines))):
            if isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call):
                func = node.exc.func
                bare = isinstance(func, ast.Name) and func.id in ("ValueError", "TypeError")
                if bare and "# caught below" not in lines[node.lineno - 1]:
                    offenders.append(f"{path.relative_to(SRC)}:{node.lineno}")
    assert offenders == []


def test_exit_codes_defined_once() -> None:
    assert (errors.EXIT_OK, errors.EXIT_FOUND_ERROR, errors.EXIT_BAD_INPUT) == (0, 1, 2)
    assert errors.EXIT_INTERRUPTED == 130
    for path in SRC.rglob("*.py"):
        if path.name == "errors.py":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in tree.body:
            targets = node.targets if isinstance(node, ast.Assign) else []
            for t in targets:
                if isinstance(t, ast.Name) and t.id.startswith("EXIT_"):
                    value = node.value  # type: ignore[union-attr]
                    assert not isinstance(value, ast.Constant), (
                        f"{path.relative_to(SRC)}: {t.id} is a literal; import it from errors"
                    )


WRONG_TYPES: dict[str, tuple[Callable[[], object], str]] = {
    "load_params": (lambda: flightmix.load_params(123), "path: expected a file name"),
    "loads_params": (lambda: flightmix.params.loads_params(5), "text: expected the text"),
    "save_params": (lambda: flightmix.save_params(5, "never.yaml"), "params: expected a ParamSet"),
    "updated": (lambda: ParamSet.empty().updated(5), "changes: expected a mapping"),
    "from_mapping": (lambda: ParamSet.from_mapping(5), "values: expected a mapping"),
    "merged_over": (lambda: ParamSet.empty().merged_over(5), "base: expected a ParamSet"),
    "Mixer": (lambda: flightmix.Mixer(5), "params: expected a ParamSet or a mapping"),
    "check_file": (lambda: flightmix.check_file(5), "path: expected a file name"),
    "check_params": (lambda: flightmix.check_params(5), "params: expected a ParamSet"),
    "load_airframe": (lambda: flightmix.load_airframe(5), "path: expected a file name"),
    "design_mixer": (lambda: flightmix.design_mixer(5), "airframe: expected an Airframe"),
}


@pytest.mark.parametrize("case", sorted(WRONG_TYPES))
def test_wrong_argument_types_name_the_argument(case: str) -> None:
    call, message = WRONG_TYPES[case]
    with pytest.raises(errors.ArgumentTypeError) as info:
        call()  # type: ignore[no-untyped-call]
    assert isinstance(info.value, TypeError)
    assert str(info.value).startswith(message), str(info.value)
    assert str(info.value).endswith("got int")
