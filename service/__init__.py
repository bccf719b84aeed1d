"""antpath service layer: CLI, REST API, storage and MCAP recording (the only I/O)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("antpath")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+source"
