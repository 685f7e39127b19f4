"""Where the package's own files are: config, maps, launch files, test data."""
import os

PACKAGE_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
