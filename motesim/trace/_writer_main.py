"""The trace writer's process: ``python _writer_main.py PATH COMPRESSION CHUNK_SIZE FLUSH_PERIOD``.

Started by :class:`motesim.trace.writer.BackgroundLink`, never imported. It loads the writer and the modules it
needs (the JSON encoders, the Foxglove messages, ``mcap``) without running the ``motesim`` package's
``__init__``, which would import the whole simulator (numpy, scipy, lark): the packages ``motesim`` and
``motesim.trace`` are entered in ``sys.modules`` as plain packages over their folders.
"""

import importlib.machinery
import importlib.util
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or ".") != here]  # not the trace folder as top-level modules
for name, folder in (("motesim", os.path.dirname(here)), ("motesim.trace", here)):
    spec = importlib.machinery.ModuleSpec(name, None, is_package=True)
    spec.submodule_search_locations = [folder]
    sys.modules[name] = importlib.util.module_from_spec(spec)

from motesim.trace.writer import serve  # noqa: E402

sys.exit(serve(sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])))
