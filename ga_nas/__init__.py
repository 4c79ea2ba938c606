"""ga-nas: a genetic-algorithm network design workbench.

Flagship application: tyre-road friction estimation after W. R. Pasterkamp (1997),
"The Tyre As Sensor To Estimate Friction".
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("ga-nas")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
