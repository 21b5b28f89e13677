"""Register the environment ids the moment Gymnasium's registry is imported, not before.

``import softarm_env`` must make ``gym.make("SoftArmCatapult-v0")`` work, yet importing the pure
analytical subpackage ``softarm_env.elastica`` (which imports the parent package) must not pull in
Gymnasium. So: if Gymnasium is already loaded, register now; otherwise a one-shot import hook
registers the ids right after ``gymnasium.envs.registration`` has been executed.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import sys

_REGISTRY_MODULE = "gymnasium.envs.registration"


class _RegisterAfterExec(importlib.abc.Loader):
    def __init__(self, loader, register):
        self._loader = loader
        self._register = register

    def create_module(self, spec):
        return self._loader.create_module(spec)

    def exec_module(self, module):
        self._loader.exec_module(module)
        self._register()


class _RegistryImportHook(importlib.abc.MetaPathFinder):
    def __init__(self, register):
        self._register = register

    def find_spec(self, fullname, path, target=None):
        if fullname != _REGISTRY_MODULE:
            return None
        sys.meta_path.remove(self)
        spec = importlib.machinery.PathFinder.find_spec(fullname, path)
        if spec is not None and spec.loader is not None:
            spec.loader = _RegisterAfterExec(spec.loader, self._register)
        return spec


def register_when_gymnasium_loads(register) -> None:
    """Call ``register()`` now if Gymnasium's registry is loaded, else right after it loads."""
    if _REGISTRY_MODULE in sys.modules:
        register()
    elif not any(isinstance(f, _RegistryImportHook) for f in sys.meta_path):
        sys.meta_path.insert(0, _RegistryImportHook(register))
