"""Results of the pipeline's jobs and of the studies' tasks, kept in the persistent cache by what they compute.

A job (:class:`~smib_analysis.pipeline_jobs.SimulationJob`, ``LinearJob``, ``CCTJob``) or a study task
(:mod:`smib_analysis.studies`: a CCT, robustness or region-of-attraction chunk) is a frozen set of
parameters; its result depends on nothing else than

* those parameters (:func:`~smib_analysis.cache.content.content_digest` of the job),
* its controller: a registry controller by the package's own source (in every key through
  :func:`smib_analysis.cache.fingerprint`); a user controller (``--controller path.py:Class``, a
  plug-in) by the SHA-256 of the file that defines its class (for a file spec, of the bytes read
  when it was imported; for a module or plug-in, of its file when first identified in the process)
  and its spec -- changing one gain in that file changes the key of that controller's jobs only;
* the numeric libraries (NumPy, SciPy, python-control and Numba versions, in the key).

:func:`cached_map` looks every job up first and computes only the misses, in one call of the given
``compute`` (a process pool), then stores them.  Not kept: a job whose controller cannot be
identified (a class defined in a script, with no file; the job is then always computed) and a result
that ``keep`` rejects (a simulation stopped by its wall-clock budget or re-run by the fallback
method: that depends on the machine's load, not on the inputs).  The cache off
(``--no-cache``, ``SMIB_ANALYSIS_NO_CACHE``) computes everything, as before.

Only inside :func:`enabled` (the report's pipeline, :meth:`smib_analysis.pipeline.Pipeline.run`): a study
or a simulation called directly (the ``cct``, ``sweep`` and ``simulate`` commands, the Python API)
computes everything as before, so that comparing two executors or two runs compares two computations.

Limit: a user controller's file is identified by its own bytes; a module it imports from elsewhere
is not part of the key (edit the file itself, or run with ``--no-cache``).
"""

from __future__ import annotations

import contextlib
import contextvars
import hashlib
import inspect
import pickle
import sys

from . import cache
from .cache.content import Unknown, content_digest

__all__ = ["controller_identity", "job_key", "cached_map", "cached_step", "enabled", "active", "VERSIONS"]

#: distributions whose versions are part of every key
VERSIONS = ("numpy", "scipy", "control", "numba")
_ACTIVE = contextvars.ContextVar("smib_analysis_jobcache", default=False)
_FIRST_SEEN: dict = {}  # class -> sha256 of its file when first identified (module specs, plug-ins)


@contextlib.contextmanager
def enabled():
    """Within this block :func:`cached_map` uses the persistent cache (the report's pipeline enters it)."""
    token = _ACTIVE.set(True)
    try:
        yield
    finally:
        _ACTIVE.reset(token)


def active() -> bool:
    """Whether :func:`cached_map` uses the cache here (inside :func:`enabled`, the cache on)."""
    return _ACTIVE.get() and cache.enabled()


def controller_identity(name) -> str | None:
    """What identifies controller ``name``'s law: ``"package"``, ``sha256:<file digest> <spec>``, or ``None``.

    ``None`` for a name this cannot trace to a file (then its jobs are not cached).
    """
    from .controllers import REGISTRY
    from .controllers.plugins import controller_class, is_user_controller, spec_of

    if name == "open_loop" or (name in REGISTRY and REGISTRY[name].__module__.startswith("smib_analysis.")
                               and not is_user_controller(name)):
        return "package"
    if not is_user_controller(name):
        return None
    try:
        cls = controller_class(name)
        module = sys.modules.get(cls.__module__)
        digest = getattr(module, "__smib_source_sha256__", None)  # a file spec: taken when it was imported
        if digest is None:  # a module spec or a plug-in: its file as it is now, once per process
            digest = _FIRST_SEEN.get(cls)
            if digest is None:
                with open(inspect.getsourcefile(cls), "rb") as fh:
                    digest = _FIRST_SEEN[cls] = hashlib.sha256(fh.read()).hexdigest()
    except (OSError, TypeError, ValueError):
        return None
    return f"sha256:{digest} {spec_of(cls) or ''}"


def job_key(job) -> dict | None:
    """The cache key of ``job`` (it has a ``controller`` attribute), or ``None`` when it cannot be cached."""
    ident = controller_identity(getattr(job, "controller", "open_loop"))
    if ident is None:
        return None
    try:
        digest = content_digest(job)
    except Unknown:
        return None
    return {"job": f"{type(job).__module__}.{type(job).__qualname__}", "content": digest, "controller": ident}


def cached_map(namespace: str, jobs, compute, keep=lambda result: True, on_hit=None) -> tuple[list, int]:
    """``(results in the order of jobs, how many were computed)``: cached results, the rest from ``compute``.

    Parameters
    ----------
    namespace : str
        Cache namespace (``"jobs"`` for the pipeline, ``"study"`` for the studies' tasks).
    jobs : sequence
        The jobs.
    compute : callable
        ``compute(list of jobs) -> list of results`` in the same order; called once, with the misses
        only, and not at all when every job is a hit.
    keep : callable
        ``keep(result) -> bool``: whether a computed result may be stored.
    on_hit : callable, optional
        Called with each result read from the cache (e.g. to mark that it took no wall time here).
    """
    jobs = list(jobs)
    if not active():
        return list(compute(jobs)), len(jobs)
    keys = [job_key(j) for j in jobs]
    results = [cache.load(namespace, k, versions=VERSIONS) if k is not None else cache.MISS for k in keys]
    todo = [i for i, r in enumerate(results) if r is cache.MISS]
    if on_hit is not None:
        for r in results:
            if r is not cache.MISS:
                on_hit(r)
    if todo:
        for i, r in zip(todo, compute([jobs[i] for i in todo])):
            results[i] = r
            if keys[i] is not None and keep(r):
                cache.store(namespace, keys[i], r, versions=VERSIONS)
    return results, len(todo)


def cached_step(namespace: str, parts, controllers, compute):
    """``compute()``, kept under the content of ``parts`` and the identities of the ``controllers`` (names).

    For a pipeline step that is not a list of jobs (the linearisations, the laws' operation counts, the
    sweeps).  Computed every time outside :func:`enabled`, when a controller cannot be identified, or when
    ``parts`` hold a value :func:`~smib_analysis.cache.content.content_digest` does not know; a value that
    does not pickle is returned without being kept.
    """
    if not active():
        return compute()
    ids = {str(n): controller_identity(n) for n in controllers}
    if any(v is None for v in ids.values()):
        return compute()
    try:
        key = {"content": content_digest(parts), "controllers": ids}
    except Unknown:
        return compute()
    hit = cache.load(namespace, key, versions=VERSIONS)
    if hit is not cache.MISS:
        return hit
    value = compute()
    try:
        cache.store(namespace, key, value, versions=VERSIONS)
    except (TypeError, AttributeError, pickle.PicklingError):
        pass  # not picklable: computed again next time
    return value
