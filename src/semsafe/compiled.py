"""``kernel``: numba's ``njit`` with a disk cache that can never load stale machine code.

numba compiles a jitted function together with every jitted function it calls, from any file,
into one piece of machine code, but its disk cache checks only the caller's own file: after an
edit to a callee in another file (``gauge_point``, say), ``njit(cache=True)`` loads the caller's
old code, old callee included. For a safety filter that is a wrong certificate.

A ``kernel``'s cache is keyed on its *source closure* instead: the SHA-256 of its own file and
of every semsafe module that file imports, directly or through other semsafe modules (read from
the import statements, wherever they stand in a file; package ``__init__`` files included). A
kernel can reach only objects its module's imports bring in, so an edit to any source a kernel
depends on changes its key, and numba compiles it anew; an edit elsewhere (the CLI, say) does
not. numba itself keys on its own version and the machine.

Code can also reach a kernel through the *types* of its arguments: a barrier kind's table is a
``NamedTuple`` class whose row function is found by type (``control.barriers.kind``), wherever
the class is defined (a test's file, say). So each compiled signature is keyed, besides, on the
source closures of the files that define the named-tuple classes in it.

The cache of a kernel is one index file shared by every process, and numba's index names the
argument types of each compiled signature: a type another process cannot import (a kind defined
in a test or a script) would make the whole index unreadable there. So a signature with a
named-tuple class from outside the semsafe package is compiled in each process and never
written to the disk cache, and an index that cannot be read is a cache miss (rewritten on the
next save), never an error.

Where the cache lives is numba's usual choice: ``NUMBA_CACHE_DIR`` if set, else the
``__pycache__`` beside the source if writable, else numba's user-wide cache folder.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import os
import re
from pathlib import Path

import numba
from numba.core import caching, config, types

PACKAGE_ROOT = Path(__file__).resolve().parent
"""The semsafe package folder: the modules whose sources key the caches."""


def _module_file(name: str) -> Path | None:
    """The file of semsafe module ``name`` (a package's ``__init__.py``), or None."""
    parts = name.split(".")
    if parts[0] != "semsafe":
        return None
    base = PACKAGE_ROOT.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


_IMPORT = re.compile(
    r"^[ \t]*(?:from[ \t]+(semsafe[\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)|import[ \t]+(semsafe[^\n]*))",
    re.MULTILINE,
)
"""An import statement naming semsafe, at the start of a line (inside a function too)."""


def imported_names(path: Path) -> set[str]:
    """The semsafe names that the import statements of ``path`` name, wherever they stand: a
    module, or a module followed by a name it holds (``from m import x`` gives m and m.x). Read
    from the text, not the syntax tree (ten times faster at import): a line of a docstring that
    reads like an import only adds a dependency, which keeps the cache key conservative."""
    names = set()
    for module, held, plain in _IMPORT.findall(path.read_text()):
        listed = re.sub(r"#[^\n]*", "", held or plain).strip("() \t\n")  # comments on any line
        words = [word.split()[0] for word in listed.split(",") if word.strip()]
        names.update([module, *(f"{module}.{word}" for word in words)] if module else words)
    return {name for name in names if name.split(".")[0] == "semsafe"}


@functools.cache
def _imported_modules(path: Path) -> frozenset[str]:
    """The semsafe modules (and the packages on their way) that ``path`` may import."""
    parts = [name.split(".") for name in imported_names(path)]
    return frozenset(".".join(p[: i + 1]) for p in parts for i in range(len(p)))


@functools.cache
def source_closure(path: str) -> tuple[Path, ...]:
    """The file ``path`` and every semsafe source it depends on through imports, sorted."""
    start = Path(path).resolve()
    seen, todo = {start}, [start]
    while todo:
        for name in _imported_modules(todo.pop()):
            dependency = _module_file(name)
            if dependency is not None and dependency not in seen:
                seen.add(dependency)
                todo.append(dependency)
    return tuple(sorted(seen))


@functools.cache
def _file_digest(file: Path) -> bytes:
    """SHA-256 of one file's name (relative to the package) and contents."""
    name = file.relative_to(PACKAGE_ROOT) if file.is_relative_to(PACKAGE_ROOT) else file
    return hashlib.sha256(str(name).encode() + b"\0" + file.read_bytes()).digest()


@functools.cache
def source_key(path: str) -> str:
    """SHA-256 (hex) of the source closure of ``path``: relative paths and contents."""
    return hashlib.sha256(b"".join(_file_digest(file) for file in source_closure(path))).hexdigest()


class _SourceClosureLocator(caching._CacheLocator):
    """numba's cache locations, with the source closure's hash as the freshness stamp."""

    def __init__(self, py_func, py_file: str) -> None:
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        subpath = self.get_suitable_cache_subpath(py_file)
        if config.CACHE_DIR:
            self._cache_path = os.path.join(config.CACHE_DIR, subpath)
        else:
            self._cache_path = os.path.join(os.path.dirname(py_file), "__pycache__")

    def get_cache_path(self) -> str:
        return self._cache_path

    def get_source_stamp(self) -> str:
        return source_key(self._py_file)

    def get_disambiguator(self) -> str:
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file: str):
        if not os.path.exists(py_file):
            return None
        locator = cls(py_func, py_file)
        try:
            locator.ensure_cache_path()
        except OSError:  # not writable: numba's user-wide folder
            from numba.misc.appdirs import AppDirs

            user_dir = AppDirs(appname="numba", appauthor=False).user_cache_dir
            locator._cache_path = os.path.join(user_dir, cls.get_suitable_cache_subpath(py_file))
            try:
                locator.ensure_cache_path()
            except OSError:
                return None
        return locator


class _SourceClosureCacheImpl(caching.CompileResultCacheImpl):
    _locator_classes = [_SourceClosureLocator]  # noqa: RUF012 (numba's class attribute)


def _named_tuple_classes(numba_type) -> set[type]:
    """The ``NamedTuple`` classes in a numba type, inside tuples too."""
    found = set()
    if isinstance(numba_type, types.BaseNamedTuple):
        found.add(numba_type.instance_class)
    if isinstance(numba_type, types.BaseTuple):
        for member in numba_type.types:
            found |= _named_tuple_classes(member)
    return found


def _signature_classes(signature) -> set[type]:
    """The named-tuple classes of a signature's argument types."""
    return set().union(*(_named_tuple_classes(t) for t in signature)) if signature else set()


def signature_key(signature) -> tuple[str, ...]:
    """Source keys of the files that define the named-tuple classes of a signature's types."""
    files = {inspect.getsourcefile(cls) for cls in _signature_classes(signature)}
    return tuple(sorted(source_key(f) for f in files if f and os.path.exists(f)))


def _outside_the_package(signature) -> bool:
    """Whether a signature names a class defined outside semsafe (module doc)."""
    return any(not cls.__module__.startswith("semsafe.") for cls in _signature_classes(signature))


class _ReadableIndex(caching.IndexDataCacheFile):
    """numba's index file, where an index that cannot be read is an empty one (module doc)."""

    def _load_index(self):
        try:
            return super()._load_index()
        except Exception:  # unpickling can raise anything a missing or changed class raises
            return {}


class _SourceClosureCache(caching.FunctionCache):
    _impl_class = _SourceClosureCacheImpl

    def __init__(self, py_func) -> None:
        super().__init__(py_func)
        stamp = self._impl.locator.get_source_stamp()
        self._cache_file = _ReadableIndex(self._cache_path, self._impl.filename_base, stamp)

    def _index_key(self, sig, codegen):
        return (*super()._index_key(sig, codegen), signature_key(sig))

    def load_overload(self, sig, target_context):
        return None if _outside_the_package(sig) else super().load_overload(sig, target_context)

    def save_overload(self, sig, data):
        if not _outside_the_package(sig):
            super().save_overload(sig, data)


def kernel(func=None, **options):
    """``numba.njit(**options)`` whose disk cache is keyed on the source closure (module doc).

    Use as ``@kernel`` or ``@kernel(inline="always")``; ``cache`` is not an option (always on,
    except for a function with no source file, compiled in each process).
    """
    if func is None:
        return functools.partial(kernel, **options)
    if "cache" in options:
        raise TypeError("kernel() always caches, keyed on its sources: do not pass cache=")
    dispatcher = numba.njit(**options)(func)
    try:
        dispatcher._cache = _SourceClosureCache(func)  # what ``njit(cache=True)`` sets, re-keyed
    except RuntimeError:  # no source file (``python -c``, a notebook): compiled in each process
        pass
    return dispatcher


def package_key() -> str:
    """SHA-256 (hex) of every semsafe source file, numba's version and this machine's CPU: it
    changes whenever any kernel's cache key may (``warm-up`` markers are named by it)."""
    digests = b"".join(_file_digest(f) for f in sorted(PACKAGE_ROOT.rglob("*.py")))
    from llvmlite import binding

    machine = f"{numba.__version__} {binding.get_host_cpu_name()}".encode()
    return hashlib.sha256(digests + machine).hexdigest()


def cache_folder() -> Path:
    """A folder beside the package's kernel caches (``NUMBA_CACHE_DIR``, else the package's
    ``__pycache__`` if writable, else numba's user-wide folder), for markers about them."""
    if config.CACHE_DIR:
        return Path(config.CACHE_DIR)
    own = PACKAGE_ROOT / "__pycache__"
    if os.access(own if own.exists() else PACKAGE_ROOT, os.W_OK):
        return own
    from numba.misc.appdirs import AppDirs

    return Path(AppDirs(appname="numba", appauthor=False).user_cache_dir)


def entry_point(dispatcher, *args):
    """The machine code of kernel ``dispatcher`` for the types of ``args`` (compiled or loaded
    now), to call with arguments of exactly those types: numba's type dispatch is skipped, which
    costs about 0.4 us per named tuple of arrays on every call. Calling it with other types is
    undefined: only for arguments whose types are fixed by construction."""
    return dispatcher.compile(tuple(numba.typeof(a) for a in args))
