"""``antpath serve``: the REST API (uvicorn) over a data directory."""

from __future__ import annotations

import argparse
import logging
import os
from pathlib import Path
from typing import Any

from antpath.service.cli.commands.plan import add_scheduler_argument, memory_size, whole_number


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``antpath serve`` subcommand and its options to ``sub``."""
    p = sub.add_parser("serve", help="run the REST API (FastAPI on uvicorn)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1, this machine only)")
    p.add_argument("--port", type=whole_number(1, 65535), default=8000,
                   help="port to listen on (default 8000)")
    p.add_argument("--data", default="antpath-data",
                   help="data directory: SQLite index, meshes, grids, recordings "
                        "(default ./antpath-data)")
    p.add_argument("--workers", type=whole_number(1, 1024), default=None, metavar="N",
                   help="planning processes (default: the CPU count)")
    add_scheduler_argument(p, what="run the plans")
    p.add_argument("--max-upload", type=whole_number(1, 2**40), default=64 * 1024 * 1024,
                   metavar="BYTES", help="largest request body in bytes (default 64 MiB)")
    p.add_argument("--max-cells", type=whole_number(1, 10**13), default=None,
                   metavar="N", help="largest grid a scene may have, in cells (default: no "
                                     "cell limit, the memory budget decides)")
    p.add_argument("--max-memory", type=memory_size, default="8G", metavar="SIZE",
                   help="memory budget of one grid: a scene whose grid would need more to "
                        "build or to plan on is refused (e.g. 8G, 512M; default 8G)")
    p.add_argument("--log-level", default="info",
                   choices=("critical", "error", "warning", "info", "debug"),
                   help="server log detail (default info)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run the API server until it is stopped; the exit code (0)."""
    import uvicorn

    from antpath.service.errors import UserError
    from antpath.service.server.app import create_app

    if not 0 < args.port < 65536:
        raise UserError(f"port {args.port} is not in 1..65535", field="--port")
    workers = args.workers or os.cpu_count() or 1
    if workers < 1:
        raise UserError("need at least one worker", field="--workers")
    # an unreachable scheduler is one error line, before the server starts
    app = create_app(Path(args.data), max_upload=args.max_upload, max_cells=args.max_cells,
                     workers=workers, warm=True, max_memory=args.max_memory,
                     scheduler=args.scheduler)
    config = uvicorn.Config(app, host=args.host, port=args.port, log_level=args.log_level,
                            timeout_graceful_shutdown=5)
    server_class(uvicorn.Server)(config).run()
    return 0


def server_class(base: type) -> type:
    """``uvicorn.Server`` that logs where the workbench is once it listens."""

    class Server(base):  # type: ignore[misc, valid-type]
        async def startup(self, sockets: Any = None) -> None:
            await super().startup(sockets=sockets)
            if not self.started:
                return
            port = self.config.port
            if port == 0 and self.servers and self.servers[0].sockets:
                port = self.servers[0].sockets[0].getsockname()[1]
            url = workbench_url(self.config.host, port)
            logging.getLogger("uvicorn.error").info(
                "antpath workbench at %s (API reference at %sdocs)", url, url)

    return Server


def workbench_url(host: str, port: int) -> str:
    """The address a browser on this machine opens.

    A wildcard host is shown as localhost, an IPv6 address in brackets.
    """
    shown = "localhost" if host in ("0.0.0.0", "::", "") else host
    if ":" in shown and not shown.startswith("["):
        shown = f"[{shown}]"
    return f"http://{shown}:{port}/"
