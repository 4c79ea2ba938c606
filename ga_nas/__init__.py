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


def __getattr__(name: str) -> str:
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            value = version("ga-nas")
        except PackageNotFoundError:  # running from a source tree that is not installed
            value = "0.0.0+unknown"
        globals()["__version__"] = value
        return value
    raise AttributeError(f"module 'ga_nas' has no attribute {name!r}")


__all__ = ["__version__"]
