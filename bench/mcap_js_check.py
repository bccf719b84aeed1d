"""Read a recording with Foxglove's own TypeScript MCAP reader (npm @mcap/core), CRCs on.

Not part of the tests (CI has no Node.js): run by hand where node is installed:

    npm install --prefix /tmp/mcapjs @mcap/core fzstd
    ANTPATH_MCAP_JS=/tmp/mcapjs/node_modules python -m bench.mcap_js_check RUN.mcap
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

MCAP_CORE_CHECK = r"""
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const fzstd = require("fzstd");
const bytes = require("fs").readFileSync(process.argv[1]);
const handlers = { zstd: (b, n) => fzstd.decompress(b, new Uint8Array(Number(n))) };
(async () => {
  const readable = { size: async () => BigInt(bytes.length),
                     read: async (o, l) => bytes.subarray(Number(o), Number(o) + Number(l)) };
  const r = await McapIndexedReader.Initialize({ readable, decompressHandlers: handlers });
  let n = 0;
  for await (const m of r.readMessages({ validateCrcs: true })) { n++; }
  const s = new McapStreamReader({ decompressHandlers: handlers, validateCrcs: true });
  s.append(bytes); while (s.nextRecord()) {}
  if (!s.done()) throw new Error("stream not done");
  console.log(n);
})().catch(e => { console.error(e.message); process.exit(1); });
"""


def main(path: str) -> int:
    node = shutil.which("node")
    modules = os.environ.get("ANTPATH_MCAP_JS")
    if node is None or not modules:
        print("needs node and ANTPATH_MCAP_JS=<dir>/node_modules", file=sys.stderr)
        return 2
    out = subprocess.run([node, "-e", MCAP_CORE_CHECK, path], capture_output=True, text=True,
                         env={**os.environ, "NODE_PATH": modules}, timeout=120)
    if out.returncode:
        print(out.stderr.strip(), file=sys.stderr)
        return 1
    print(f"@mcap/core read {out.stdout.strip()} messages with CRCs checked")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
