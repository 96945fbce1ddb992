"""flock-view: a ground-station view of the flock's LCM traffic in the browser (docs/man/flock-view.1)."""
import pkgutil

# The build tree's python/flock/view/ (and the installed package's flock/view/) holds
# libflock_view_geodetic.so, which geo.py looks for along this __path__.
__path__ = pkgutil.extend_path(__path__, __name__)
