"""Where a user's controllers come from: a file or a module the user names, or an installed plug-in.

A controller *spec* (:func:`parse_spec`) is one of

``path/to/file.py:ClassName``
    a Python file, imported with :func:`smib_analysis.fileio.modules.import_file` under the module
    name ``smib_user_<stem>_<12 hex digits of the absolute path>`` (one name per file, the same in
    every process);
``package.module:ClassName``
    an importable module (:func:`importlib.import_module`);
``NAME``
    a registry name, a user controller already loaded in this process, or an installed plug-in:
    an entry point ``NAME = "package.module:ClassName"`` of the group :data:`ENTRY_POINT_GROUP`
    (``[project.entry-points."smib_analysis.controllers"]`` in the plug-in's ``pyproject.toml``),
    whose class must declare the same ``name``.

Loading is always an explicit choice of the user (``--controller SPEC``, :func:`load_controller`);
a configuration file or the report configuration only ever names controllers already loaded.  The
class must subclass :class:`~smib_analysis.controllers.declare.UserController`; its declaration is
checked at once (:meth:`~smib_analysis.controllers.declare.UserController.validate`), and it is
registered in this process under its ``name``.

Worker processes: :func:`resolve` returns a :class:`ControllerRef`, the controller's name as a
``str`` that also carries its spec.  It is what the studies' and the pipeline's tasks hold as
"controller"; pickled (a Dask ``spawn`` worker), it travels as ``(name, spec)`` and registers the
spec in the receiving process, which imports the file or module on first use -- compiled code is
never pickled.
"""

from __future__ import annotations

import hashlib
import importlib
import os
import re
import stat
import sys

from .. import bounds
from ..errors import SmibInputError
from ..fileio.modules import import_file
from .declare import UserController, loaded_spec, register_loaded
from .usercode import describe_class, user_call

__all__ = ["ENTRY_POINT_GROUP", "ControllerRef", "parse_spec", "load_controller", "resolve", "controller_class",
           "spec_of", "user_controller_names", "installed_plugins", "rebuild_controller", "is_user_controller",
           "unregister_controller", "SPEC_HELP"]

#: the entry-point group of installed controller plug-ins
ENTRY_POINT_GROUP = "smib_analysis.controllers"
#: how the error messages describe a spec
SPEC_HELP = ("a registry name, path/to/file.py:ClassName, package.module:ClassName or an installed plug-in "
             f"(entry-point group {ENTRY_POINT_GROUP}; 'smib-analysis list' shows them)")
_IDENT = r"[A-Za-z_][A-Za-z0-9_]*"
_FILE_SPEC = re.compile(rf"(?P<path>.+\.py):(?P<cls>{_IDENT})\Z")
_MODULE_SPEC = re.compile(rf"(?P<mod>{_IDENT}(\.{_IDENT})*):(?P<cls>{_IDENT})\Z")
_SPECS: dict[str, str] = {}      # controller name -> spec
_CLASSES: dict[str, type] = {}   # spec -> class
_REFS: dict[str, "ControllerRef"] = {}


class ControllerRef(str):
    """A user controller's name (a ``str``: it compares, hashes and prints as the name) carrying its ``spec``."""

    def __new__(cls, name: str, spec: str):
        obj = super().__new__(cls, name)
        obj.spec = spec
        return obj

    def __reduce__(self):
        return (_ref, (str(self), self.spec))

    def __repr__(self):
        return str.__repr__(str(self))


def _ref(name: str, spec: str) -> ControllerRef:
    """The reference of ``name`` in this process, registering ``spec`` for it when it is new (unpickling)."""
    _SPECS.setdefault(name, spec)
    if name not in _REFS:
        _REFS[name] = ControllerRef(name, _SPECS[name])
    return _REFS[name]


def parse_spec(text) -> tuple:
    """``("file", absolute path, class)``, ``("module", module, class)`` or ``("name", text, None)``."""
    if not isinstance(text, str) or not text.strip() or "\0" in text:
        raise SmibInputError("controller", text, SPEC_HELP)
    m = _FILE_SPEC.match(text)
    if m:
        return "file", os.path.realpath(os.path.expanduser(m["path"])), m["cls"]
    m = _MODULE_SPEC.match(text)
    if m:
        return "module", m["mod"], m["cls"]
    if ":" in text or "/" in text or os.sep in text:
        raise SmibInputError("controller", text, SPEC_HELP)
    return "name", text, None


def _file_module(path: str) -> str:
    """The module name a controller file is imported under (see the module notes)."""
    stem = re.sub(r"\W", "_", os.path.splitext(os.path.basename(path))[0])
    return f"smib_user_{stem}_{hashlib.sha256(path.encode('utf-8')).hexdigest()[:12]}"


def _import_file(path: str, spec_text: str):
    try:
        st = os.stat(path)
    except OSError as exc:
        raise SmibInputError("controller file", path, f"an existing Python file ({exc.strerror})") from None
    if not stat.S_ISREG(st.st_mode):
        raise SmibInputError("controller file", path, "a regular file (not a folder, FIFO or device)")
    if st.st_size > bounds.MAX_INPUT_BYTES:
        raise SmibInputError("controller file", path, f"a file of at most {bounds.MAX_INPUT_BYTES} bytes")
    name = _file_module(path)
    if name in sys.modules:
        return sys.modules[name]
    def execute(run, mod):
        try:  # the digest of the bytes imported: what identifies the law's cached results (smib_analysis.jobcache)
            with open(path, "rb") as fh:
                mod.__smib_source_sha256__ = hashlib.sha256(fh.read()).hexdigest()
        except OSError:
            pass
        user_call(spec_text, "import", run, mod, allowed="a file that imports cleanly")
    module = import_file(name, path, execute)
    if module is None:
        raise SmibInputError("controller file", path, "a Python source file ending in .py")
    return module


def _import_module(mod: str, spec_text: str):
    return user_call(spec_text, "import", importlib.import_module, mod, allowed="an importable module")


def load_controller(spec: str) -> type:
    """Import the class named by ``spec`` (a file or module spec), check it and register it; returns the class.

    Loading the same spec again returns the same class (the file is imported once per process).

    Raises
    ------
    SmibInputError
        A bad spec, a file or module that does not import, no such class, a class that is not a
        :class:`~smib_analysis.controllers.declare.UserController`, an invalid declaration, or a
        name another loaded controller already has.
    """
    kind, target, clsname = parse_spec(spec)
    if kind == "name":
        raise SmibInputError("controller", spec, "path/to/file.py:ClassName or package.module:ClassName")
    canonical = f"{target}:{clsname}"
    if canonical in _CLASSES:
        return _CLASSES[canonical]
    module = _import_file(target, spec) if kind == "file" else _import_module(target, spec)
    cls = getattr(module, clsname, None)
    if not (isinstance(cls, type) and issubclass(cls, UserController) and cls is not UserController):
        found = sorted(k for k, v in vars(module).items()
                       if isinstance(v, type) and issubclass(v, UserController) and v is not UserController)
        raise SmibInputError("controller", spec, f"a UserController subclass named {clsname} in {target} (found: "
                             + (", ".join(found) or "none") + ")")
    taken = _SPECS.get(getattr(cls, "name", None))
    if taken is not None and taken != canonical:
        raise SmibInputError("controller", spec, f"a controller whose name is free ({cls.name!r} is already loaded "
                                                 f"from {taken})")
    _SPECS[cls.name] = canonical  # registered first: the check below may pickle a reference
    try:
        _instantiate(cls, spec)
    except BaseException:
        if _SPECS.get(cls.name) == canonical:
            del _SPECS[cls.name]
        raise
    _CLASSES[canonical] = cls
    register_loaded(cls, canonical, rebuild_controller)
    _ref(cls.name, canonical)
    return cls


def _instantiate(cls, spec, gains=None):
    """``cls(gains)``; an error raised by the user's own code becomes one SmibInputError line."""
    return user_call(describe_class(cls), "declaration", cls, gains)


def _entry_points():
    from importlib import metadata
    return list(metadata.entry_points(group=ENTRY_POINT_GROUP))


def installed_plugins() -> list:
    """``[{"name", "value", "distribution"}]`` of the installed plug-ins (nothing is imported)."""
    out = []
    for ep in _entry_points():
        dist = getattr(getattr(ep, "dist", None), "name", None)
        out.append({"name": ep.name, "value": ep.value, "distribution": dist})
    return sorted(out, key=lambda d: d["name"])


def _plugin(name: str) -> type | None:
    for ep in _entry_points():
        if ep.name == name:
            cls = load_controller(ep.value)
            if cls.name != name:
                raise SmibInputError("plug-in", name, f"an entry point named like its class's name ({ep.value} "
                                                      f"declares name {cls.name!r})")
            return cls
    return None


def resolve(text) -> str:
    """The controller name of ``text``: ``"open_loop"``, a registry name, or a :class:`ControllerRef`.

    ``text`` is a registry name, ``"open_loop"``, a loaded user controller's name, a spec (loaded
    now, see :func:`load_controller`) or an installed plug-in's name (loaded now).
    """
    from . import REGISTRY
    if isinstance(text, ControllerRef):
        return _ref(str(text), text.spec)
    if text == "open_loop" or text in REGISTRY:
        return text
    kind, target, _ = parse_spec(text)
    if kind == "name":
        if target in _SPECS:
            return _ref(target, _SPECS[target])
        cls = _plugin(target)
        if cls is None:
            names = ("open_loop", *REGISTRY, *_SPECS, *(p["name"] for p in installed_plugins()))
            raise SmibInputError("controller", text, "one of " + ", ".join(map(repr, dict.fromkeys(names)))
                                 + ", or path/to/file.py:ClassName or package.module:ClassName")
        return _ref(cls.name, _SPECS[cls.name])
    cls = load_controller(text)
    return _ref(cls.name, _SPECS[cls.name])


def is_user_controller(name) -> bool:
    """True for the name of a user controller registered in this process."""
    return isinstance(name, str) and name in _SPECS


def user_controller_names() -> tuple:
    """The :class:`ControllerRef` of every user controller registered in this process, in loading order."""
    return tuple(_ref(n, s) for n, s in _SPECS.items())


def controller_class(name) -> type:
    """The class of the registered user controller ``name`` (imported now if only its spec is known)."""
    if name not in _SPECS:
        raise SmibInputError("controller", name, SPEC_HELP)
    spec = _SPECS[name]
    return _CLASSES[spec] if spec in _CLASSES else load_controller(spec)


def unregister_controller(name) -> None:
    """Forget the user controller ``name`` in this process (the inverse of :func:`load_controller`).

    Its name is free again: loading the same spec imports the file afresh (an edited file gives its new
    law), and another class may take the name.  A controller instance or :class:`ControllerRef` that is
    still held elsewhere stays usable: unpickled or resolved, it registers its spec again.  A module
    spec's module stays imported (it is the user's; only this registry forgets it).

    Raises
    ------
    SmibInputError
        ``name`` is a built-in controller (the registry's or ``"open_loop"``), or no user controller
        registered in this process.
    """
    from . import REGISTRY
    if isinstance(name, str) and (name in REGISTRY or name == "open_loop"):
        raise SmibInputError("controller", name, "the name of a user controller (the built-in controllers "
                                                 "cannot be unregistered)")
    if not is_user_controller(name):
        raise SmibInputError("controller", name, "one of the user controllers registered in this process ("
                             + (", ".join(map(repr, map(str, _SPECS))) or "none") + ")")
    spec = _SPECS.pop(str(name))
    _REFS.pop(str(name), None)
    cls = _CLASSES.pop(spec, None)
    if cls is not None:  # what its instances derived (a fresh load is another class: nothing else would read it)
        from .declare import forget_class
        forget_class(cls)
    kind, target, _ = parse_spec(spec)
    if kind == "file":  # the package's own module name for the file: a later load imports it again
        sys.modules.pop(_file_module(target), None)


def spec_of(cls) -> str | None:
    """The spec a loaded class came from, or ``None`` (a class defined and used in a script)."""
    return loaded_spec(cls)


def rebuild_controller(spec: str, values):
    """Unpickle a user controller: its class from ``spec`` (imported once per process) and its gain values."""
    cls = load_controller(spec)
    return _instantiate(cls, spec, cls.gains_type(*values))
