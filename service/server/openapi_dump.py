"""Print the API's OpenAPI document.

``python -m antpath.service.server.openapi_dump > openapi/openapi.json``

The committed ``openapi/openapi.json`` must equal this output (a test checks it).
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path
from typing import Any


def spec() -> dict[str, Any]:
    """The OpenAPI document of an app made on a throwaway data directory."""
    from antpath.service.server.app import create_app

    with tempfile.TemporaryDirectory() as d:
        app = create_app(Path(d), workers=1)
        doc = app.openapi()
        app.state.store.close()
        return doc


def dumps(doc: dict[str, Any]) -> str:
    """The document as the committed JSON text: sorted keys, 2-space indents, a final newline."""
    return json.dumps(doc, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def main() -> int:
    """Write the API's OpenAPI document to stdout; the exit code (0)."""
    sys.stdout.write(dumps(spec()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
