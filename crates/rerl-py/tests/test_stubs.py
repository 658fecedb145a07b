"""The stubs `_rerl.pyi` against the extension module: the same names, members and parameters;
the test hooks out of the public surface; the typing files in the installed package."""

import ast
import inspect
import pathlib
from typing import Dict, List, Optional, Set

import rerl
from rerl import _rerl

PACKAGE = pathlib.Path(rerl.__file__).resolve().parent
# The stub's own helpers: `_Path` (an alias) and `_Testing` (the type of the private submodule).
STUB_ONLY = {"_Path", "_Testing"}


def stub() -> ast.Module:
    return ast.parse((PACKAGE / "_rerl.pyi").read_text())


def defined_name(node: ast.stmt) -> Optional[str]:
    """The name a class, a function or an annotated name defines; None for other statements."""
    if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
        return node.name
    if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
        return node.target.id
    return None


def top_level_names(tree: ast.Module) -> Set[str]:
    names: Set[str] = set()
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return names - STUB_ONLY


def classes(tree: ast.Module) -> Dict[str, ast.ClassDef]:
    return {n.name: n for n in tree.body if isinstance(n, ast.ClassDef) and n.name not in STUB_ONLY}


def public(names: List[str]) -> Set[str]:
    return {n for n in names if not n.startswith("_")}


def parameters(function: ast.FunctionDef) -> List[str]:
    """`name` or `*name` (keyword-only) for each parameter but `self`."""
    args = function.args
    positional = [a.arg for a in args.posonlyargs + args.args if a.arg != "self"]
    return positional + [f"*{a.arg}" for a in args.kwonlyargs]


def runtime_parameters(obj: object) -> List[str]:
    out = []
    for p in inspect.signature(obj).parameters.values():  # type: ignore[arg-type]
        if p.name in ("self", "cls", "$self", "$cls"):
            continue
        out.append(f"*{p.name}" if p.kind is inspect.Parameter.KEYWORD_ONLY else p.name)
    return out


def test_the_installed_package_ships_its_types() -> None:
    for name in ("py.typed", "_rerl.pyi", "_types.py"):
        assert (PACKAGE / name).is_file(), f"{name} is not in the installed package {PACKAGE}"


def test_the_stub_names_what_the_module_exports() -> None:
    runtime = {n for n in dir(_rerl) if not n.startswith("__")}
    assert top_level_names(stub()) == runtime


def test_each_class_has_the_stubs_members() -> None:
    for name, node in classes(stub()).items():
        cls = getattr(_rerl, name)
        members = [n.name for n in node.body if isinstance(n, ast.FunctionDef)]
        members += [n.target.id for n in node.body if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)]
        if issubclass(cls, BaseException):
            # An exception's attribute is set on the instance that `fit` raises.
            assert public(members) == {"stop_reason"}
            continue
        assert public(members) == public(dir(cls)), name


def test_functions_and_methods_take_the_stubs_parameters() -> None:
    tree = stub()
    checked = 0
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            assert parameters(node) == runtime_parameters(getattr(_rerl, node.name)), node.name
            checked += 1
    for name, cls_node in classes(tree).items():
        cls = getattr(_rerl, name)
        for member in cls_node.body:
            if not isinstance(member, ast.FunctionDef) or member.name.startswith("__"):
                continue
            if any(isinstance(d, ast.Name) and d.id == "property" for d in member.decorator_list):
                continue
            assert parameters(member) == runtime_parameters(getattr(cls, member.name)), f"{name}.{member.name}"
            checked += 1
        init = [m for m in cls_node.body if isinstance(m, ast.FunctionDef) and m.name == "__init__"]
        if init:
            assert parameters(init[0]) == runtime_parameters(cls), f"{name}()"
            checked += 1
    assert checked >= 30


def test_the_test_hooks_are_private() -> None:
    public_names = [n for n in dir(_rerl) if not n.startswith("_")] + list(rerl.__all__)
    assert not [n for n in public_names if "test" in n.lower() or "panic" in n.lower()]
    assert "_testing" not in rerl.__all__ and not hasattr(rerl, "_testing")
    assert {"panic", "panic_in_worker"} <= set(dir(_rerl._testing))
    # In the stubs, the hooks are in the private part, after every public name.
    order = [name for name in map(defined_name, stub().body) if name is not None]
    assert order[-2:] == ["_Testing", "_testing"]
    assert all(not n.startswith("_") for n in order[:-2])


def test_gym_constants_come_from_rust() -> None:
    assert (rerl.gym.SIZE, rerl.gym.STATION_VISITS) == (_rerl.SIZE, _rerl.STATION_VISITS) == (17, 2)
    assert rerl.gym.MINIGRID_ACTIONS == _rerl.ACTIONS
    assert _rerl.ACTIONS == ("left", "right", "forward", "pickup", "drop", "toggle", "done")
