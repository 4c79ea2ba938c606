"""ga-nas: a genetic-algorithm network design workbench.

Flagship application: tyre-road friction estimation after W. R. Pasterkamp (1997),
"The Tyre As Sensor To Estimate Friction".
"""

# Nothing heavy is imported here at start-up (the version is looked up on first use): `ga-nas`
# installs its Ctrl-C guard as early as it can (ga_nas.cli), and this module loads before it.
# The kernel pins (ga_nas/machine.py) go into the environment now, before torch or numpy load,
# so that every process this one starts computes with them.
from ga_nas.machine import apply_to_environ as _apply_kernel_pins

_apply_kernel_pins()


#: The Python face (ga_nas/api.py): ``ga_nas.run``, ``ga_nas.open_run`` ..., loaded on first use.
_PUBLIC = ("RunConfig", "OpenedRun", "load_config", "run", "resume", "open_run", "make_dataset", "load_model",
           "load_estimator")


def __getattr__(name: str):  # noqa: ANN202 - a name of the public face or the version
    if name in _PUBLIC:
        import importlib

        # by name, not an import statement: the face sits at the top of the layers
        # (pyproject.toml), and ``from ga_nas import __version__`` below must not reach it
        value = getattr(importlib.import_module("ga_nas.api"), name)
        globals()[name] = value
        return value
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            value = version("ga-nas")
        except PackageNotFoundError:  # running from a source tree that is not installed
            value = "0.0.0+unknown"
        globals()["__version__"] = value
        return value
    raise AttributeError(f"module 'ga_nas' has no attribute {name!r}")


__all__ = ["__version__", *_PUBLIC]
